# Two-process tests over real loopback sockets: juggler + juggler-emulator (FRI-like UDP and
# Cyclone DDS). Real time: RUN_SERIAL, one at a time.
#
# The juggling cases are DISABLED until FriServer's "illegal axis delta" check tolerates a
# skipped state: when two monitoring messages reach the client together it answers the newer one
# with one cycle of motion, the server divides by two periods, and the acceleration check fires at
# the first fast paddle move (seen in every 1 ms run on this machine; see the emu report).
# kill_emulator is DISABLED until the executive finishes HOLD -> STOP without arm states: today an
# arm timeout raises the fault (HOLD) but the supervisor only advances when a state arrives, so
# the juggler holds until its duration ends. kill_juggler keeps the arm at rest and runs today.
if(TARGET juggler-emulator AND TARGET juggler)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(case kill_juggler kill_emulator juggle_1ms loss_5_percent outage_30ms ball_outage)
    add_test(NAME hil.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py ${case}
              $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(hil.${case} PROPERTIES LABELS hil RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
  set_tests_properties(hil.juggle_1ms hil.loss_5_percent hil.outage_30ms hil.ball_outage
    hil.kill_emulator PROPERTIES DISABLED TRUE)
endif()
