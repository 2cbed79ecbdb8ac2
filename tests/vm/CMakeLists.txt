# Tests that need a kernel with SocketCAN, inside a qemu VM (tests/vm/vm-run.sh: Debian's kernel,
# downloaded once into build/<preset>/vm/). Label `vm`, one at a time (RUN_SERIAL: each boots a
# 2-vCPU VM and runs in real time), the closed loop among them (closed_loop_vcan: the emulator's
# plant on MuJoCo, 5 ms). The Simbody real-time measurement inside the VM carries the label
# `vm_closed_loop` instead: a measurement, not run by scripts/test.sh (docs/results.md, "The ball
# over CAN").
#   python3 tests/vm/can_vm_test.py CASE build/release . /tmp/vm
if(TARGET juggler-can-ball AND TARGET juggler AND TARGET juggler-emulator)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(case runner_status_and_files runner_panic_fails runner_cannot_start_fails runner_timeout_fails
               stream_200hz_10s
               cansend_frames_and_rejects error_frames_and_silence configure_errors closed_loop_vcan)
    add_test(NAME vm.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/can_vm_test.py ${case}
              ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(vm.${case} PROPERTIES LABELS vm RUN_SERIAL TRUE TIMEOUT 400)
  endforeach()
  foreach(case simbody_realtime_in_vm)
    add_test(NAME vm_closed_loop.${case}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/can_vm_test.py ${case}
              ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/work)
    set_tests_properties(vm_closed_loop.${case} PROPERTIES LABELS vm_closed_loop RUN_SERIAL TRUE TIMEOUT 600)
  endforeach()
endif()
