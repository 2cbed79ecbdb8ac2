# The CAN decode path's fuzz target (included from tests/fuzz/CMakeLists.txt).
# JUGGLER_BUILD_FUZZ=ON (the fuzz preset, clang): a libFuzzer binary; otherwise the same entry point
# replays the committed seed corpus as an ordinary ctest test.
if(TARGET juggler_can_codec)
  if(JUGGLER_BUILD_FUZZ)
    add_executable(juggler_fuzz_can_frame ${CMAKE_CURRENT_LIST_DIR}/can_frame_fuzz.cpp)
    target_compile_options(juggler_fuzz_can_frame PRIVATE -fsanitize=fuzzer)
    target_link_options(juggler_fuzz_can_frame PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(juggler_fuzz_can_frame ${CMAKE_CURRENT_LIST_DIR}/can_frame_fuzz.cpp
      ${CMAKE_CURRENT_LIST_DIR}/replay_main.cpp)
    add_test(NAME fuzz_replay_can_frame COMMAND juggler_fuzz_can_frame
      ${CMAKE_CURRENT_LIST_DIR}/corpus/can_frame)
    set_tests_properties(fuzz_replay_can_frame PROPERTIES LABELS unit)
  endif()
  target_link_libraries(juggler_fuzz_can_frame PRIVATE juggler_can_codec juggler_warnings)
endif()
