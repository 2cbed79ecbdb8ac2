# tests for drivers/can on the host: the codec, assembler and error-frame decoding (pure), and
# configure's messages (real system calls; this kernel has no AF_CAN, so the socket's data path is
# tested in the VM, tests/vm/, label vm).
juggler_add_gtest(can_codec_test SOURCES can_codec_test.cpp LIBS juggler_can_codec juggler_core)
juggler_add_gtest(can_host_socket_test SOURCES can_host_socket_test.cpp LIBS juggler_can)
foreach(t can_codec_test can_host_socket_test)
  juggler_label_gtest(${t} driver)
endforeach()
juggler_add_gtest(can_config_test SOURCES can_config_test.cpp LIBS juggler_can_config)
if(TARGET juggler AND TARGET juggler-emulator)
  add_test(NAME can_hil_configure_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/can_hil_configure_test.sh
           $<TARGET_FILE:juggler> $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR})
  set_tests_properties(can_hil_configure_test PROPERTIES LABELS unit)
endif()
