# Two-process tests over real loopback sockets: juggler + juggler-emulator (FRI-like UDP and
# Cyclone DDS). Real time: RUN_SERIAL, one at a time, about 2.5 minutes together.
if(TARGET juggler-emulator AND TARGET juggler)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(case juggle_1ms loss_5_percent outage_30ms kill_juggler kill_emulator ball_outage)
    add_test(NAME hil.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py ${case}
              $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(hil.${case} PROPERTIES LABELS hil RUN_SERIAL TRUE TIMEOUT 120)
  endforeach()
endif()
