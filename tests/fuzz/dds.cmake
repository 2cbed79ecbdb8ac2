# The DDS sample check fuzz target (included from tests/fuzz/CMakeLists.txt).
# JUGGLER_BUILD_FUZZ=ON (the fuzz preset, clang): a libFuzzer binary; otherwise the same entry point
# replays the committed seed corpus as an ordinary ctest test.
if(TARGET juggler_dds_check)
  if(JUGGLER_BUILD_FUZZ)
    add_executable(juggler_fuzz_dds_sample ${CMAKE_CURRENT_LIST_DIR}/dds_sample_fuzz.cpp)
    target_compile_options(juggler_fuzz_dds_sample PRIVATE -fsanitize=fuzzer)
    target_link_options(juggler_fuzz_dds_sample PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(juggler_fuzz_dds_sample ${CMAKE_CURRENT_LIST_DIR}/dds_sample_fuzz.cpp
      ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp)
    add_test(NAME fuzz_replay_dds_sample COMMAND juggler_fuzz_dds_sample
      ${CMAKE_CURRENT_LIST_DIR}/corpus/dds_sample)
    set_tests_properties(fuzz_replay_dds_sample PROPERTIES LABELS unit)
  endif()
  target_link_libraries(juggler_fuzz_dds_sample PRIVATE juggler_dds_check juggler_warnings)
endif()
