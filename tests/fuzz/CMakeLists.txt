# Fuzz targets for the FRI decoders.
# - JUGGLER_BUILD_FUZZ=ON (the `fuzz` preset, clang): libFuzzer binaries, run by scripts/fuzz.sh.
# - otherwise: the same entry points replay the committed seed corpus as ordinary ctest tests.
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
foreach(target fri_monitor fri_command)
  if(JUGGLER_BUILD_FUZZ)
    add_executable(juggler_fuzz_${target} fuzz_${target}.cpp)
    target_compile_options(juggler_fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(juggler_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(juggler_fuzz_${target} fuzz_${target}.cpp replay_main.cpp)
    add_test(NAME fuzz_replay_${target} COMMAND juggler_fuzz_${target} ${_corpus}/${target})
    set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(juggler_fuzz_${target} PRIVATE juggler_fri juggler_warnings)
endforeach()
if(NOT JUGGLER_BUILD_FUZZ)
  add_executable(juggler_fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
  target_link_libraries(juggler_fuzz_make_seeds PRIVATE juggler_fri)
endif()
# The DDS sample check fuzz target (dds branch).
include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)
# The CAN decode path's fuzz target (can branch).
include(${CMAKE_CURRENT_SOURCE_DIR}/can.cmake)
