# Fuzz targets for the FRI decoders.
# - JUGGLER_BUILD_FUZZ=ON (the `fuzz` preset, clang): libFuzzer binaries, run by scripts/fuzz.sh.
# - otherwise: the same entry points replay the committed seed corpus as ordinary ctest tests.
# juggler_fuzz_target(NAME SOURCE LIBRARIES...): the target juggler_fuzz_NAME from SOURCE, linked
# with LIBRARIES; with JUGGLER_BUILD_FUZZ a libFuzzer binary, otherwise the same entry point with
# replay_main.cpp, run over the seed corpus corpus/NAME as the unit test fuzz_replay_NAME.
function(juggler_fuzz_target name source)
  set(target juggler_fuzz_${name})
  if(JUGGLER_BUILD_FUZZ)
    add_executable(${target} ${source})
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${source} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/replay_main.cpp)
    add_test(NAME fuzz_replay_${name} COMMAND ${target}
      ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/corpus/${name})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS unit)
  endif()
  target_link_libraries(${target} PRIVATE ${ARGN} juggler_warnings)
endfunction()

foreach(target fri_monitor fri_command)
  juggler_fuzz_target(${target} fuzz_${target}.cpp juggler_fri)
endforeach()
if(NOT JUGGLER_BUILD_FUZZ)
  add_executable(juggler_fuzz_make_seeds EXCLUDE_FROM_ALL make_seeds.cpp)
  target_link_libraries(juggler_fuzz_make_seeds PRIVATE juggler_fri)
endif()
# The DDS sample check fuzz target (dds branch).
include(${CMAKE_CURRENT_SOURCE_DIR}/dds.cmake)
# The CAN decode path's fuzz target (can branch).
include(${CMAKE_CURRENT_SOURCE_DIR}/can.cmake)
