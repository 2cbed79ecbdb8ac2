# Two-process tests over real loopback sockets: juggler + juggler-emulator (FRI-like UDP and
# Cyclone DDS), each case asserting the reaction it is named for (tests/hil/hil_test.py). Real
# time: RUN_SERIAL, one at a time. Manual run of one case:
#   python3 tests/hil/hil_test.py CASE build/release/bin/juggler build/release/bin/juggler-emulator . /tmp/hil
# juggle_1ms and juggle_2ms run 20 s each here; HIL_DURATION_S=60 gives the 60 s acceptance runs.
if(TARGET juggler-emulator AND TARGET juggler)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(case juggle_1ms juggle_2ms loss_5_percent outage_30ms outage_100ms kill_juggler
               kill_emulator ball_outage bad_datagrams)
    add_test(NAME hil.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py ${case}
              $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(hil.${case} PROPERTIES LABELS hil RUN_SERIAL TRUE TIMEOUT 180)
  endforeach()
endif()
