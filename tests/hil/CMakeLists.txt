# Two-process tests over real loopback sockets: juggler + juggler-emulator (FRI-like UDP and
# Cyclone DDS), each case asserting the reaction it is named for (tests/hil/hil_test.py). Real
# time: RUN_SERIAL, one at a time. Manual run of one case:
#   python3 tests/hil/hil_test.py CASE build/release/bin/juggler build/release/bin/juggler-emulator . /tmp/hil
# juggle_1ms and juggle_2ms run 20 s each here; HIL_DURATION_S=60 gives the 60 s acceptance runs.
# juggle_1ms_mujoco is juggle_1ms with the emulator's plant on MuJoCo; HIL_EMULATOR_SETS (see
# hil_test.py) runs every case against it.
if(TARGET juggler-emulator AND TARGET juggler)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(case juggle_1ms juggle_2ms juggle_1ms_mujoco loss_5_percent loss_0_3_percent outage_30ms outage_100ms kill_juggler
               kill_emulator ball_outage bad_datagrams two_runs no_ball connect_timeout telemetry live_state
               flight_recorder realtime
               mode_hold mode_home mode_t1 mode_home_too_far)
    add_test(NAME hil.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hil_test.py ${case}
              $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(hil.${case} PROPERTIES LABELS hil RUN_SERIAL TRUE TIMEOUT 180
      ENVIRONMENT "JUGGLER_DDS_STATE=$<TARGET_FILE:juggler-dds-state>")
  endforeach()
endif()

# The hostile-controller suite (tests/hil/README.md): the juggler against a scripted FRI 1.x robot
# that applies only the answer to its newest message and holds otherwise, judged per robot period
# on the robot's own log. Label `hostile` (run in release and under ASan), one test per case and
# controller period, RUN_SERIAL. Debian's /usr/bin/python3: it has python3-protobuf and python3-yaml
# (a python3 earlier on the PATH may not). Manual run of one case:
#   /usr/bin/python3 tests/hil/hostile_test.py CASE 1|2 build/release/bin/juggler \
#       build/release/bin/juggler-dds-ball . /tmp/hostile
if(TARGET juggler AND TARGET juggler-dds-ball)
  find_program(JUGGLER_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
  set(hostile_cases clean_homing lost_message late_answer juggler_stall_20 juggler_stall_45
      near_limit quality_fair safety_stop period_mismatch foreign_port sequence_jump
      implausible_ipo_wait implausible_ipo_active stamp_spike sigint_moving second_sigint
      duration_end_moving foreign_tracker)
  # The controller and its judge on their own: hand-made logs, and the robot against a scripted
  # client that re-bases (judged clean) and one that resumes its trajectory (caught).
  add_test(NAME hostile.selftest
    COMMAND ${JUGGLER_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_selftest.py
            ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/hostile/selftest)
  set_tests_properties(hostile.selftest PROPERTIES LABELS hostile RUN_SERIAL TRUE TIMEOUT 120)
  foreach(case ${hostile_cases})
    foreach(period 1 2)
      add_test(NAME hostile.${case}_${period}ms
        COMMAND ${JUGGLER_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/hostile_test.py ${case} ${period}
                $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-dds-ball> ${PROJECT_SOURCE_DIR}
                ${CMAKE_CURRENT_BINARY_DIR}/hostile)
      set_tests_properties(hostile.${case}_${period}ms PROPERTIES LABELS hostile RUN_SERIAL TRUE
                           TIMEOUT 120)
    endforeach()
  endforeach()
endif()
