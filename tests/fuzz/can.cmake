# The CAN decode path's fuzz target (included from tests/fuzz/CMakeLists.txt).
# juggler_fuzz_target (tests/fuzz/CMakeLists.txt): a libFuzzer binary or the corpus replayed as a test.
if(TARGET juggler_can_codec)
  juggler_fuzz_target(can_frame ${CMAKE_CURRENT_LIST_DIR}/can_frame_fuzz.cpp juggler_can_codec)
endif()
