# The DDS sample check fuzz target (included from tests/fuzz/CMakeLists.txt).
# juggler_fuzz_target (tests/fuzz/CMakeLists.txt): a libFuzzer binary or the corpus replayed as a test.
if(TARGET juggler_dds_check)
  juggler_fuzz_target(dds_sample ${CMAKE_CURRENT_LIST_DIR}/dds_sample_fuzz.cpp juggler_dds_check)
endif()
