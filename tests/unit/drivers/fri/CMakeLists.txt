# tests for drivers/fri
# Codec, framing, time sync, histogram: no sockets, may run in parallel.
juggler_add_gtest(juggler_fri_codec_tests
  SOURCES
    codec_test.cpp
    framing_test.cpp
    time_sync_test.cpp
  LIBS juggler_fri)

# Client, server and the socket itself over real UDP on loopback (ephemeral ports): serial, so their timing is not
# disturbed by other tests.
add_executable(juggler_fri_socket_tests fri_client_test.cpp fri_server_test.cpp udp_test.cpp)
target_include_directories(juggler_fri_socket_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(juggler_fri_socket_tests PRIVATE juggler_fri GTest::gtest GTest::gtest_main
                      juggler_warnings)
gtest_discover_tests(juggler_fri_socket_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit RUN_SERIAL TRUE)

# Heap-allocation count over the client's and server's cycle (under ASan and TSan rt_core's
# alloc_guard counts through the sanitizer's allocation hooks).
add_executable(juggler_fri_alloc_tests fri_alloc_test.cpp)
target_include_directories(juggler_fri_alloc_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(juggler_fri_alloc_tests PRIVATE juggler_fri juggler_core GTest::gtest
                      GTest::gtest_main juggler_warnings)
gtest_discover_tests(juggler_fri_alloc_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit RUN_SERIAL TRUE)

foreach(t juggler_fri_codec_tests juggler_fri_alloc_tests)
  juggler_label_gtest(${t} driver)
endforeach()
# Threads and kernel receive stamps (SO_TIMESTAMPNS): qemu-aarch64 here has neither.
juggler_label_gtest(juggler_fri_socket_tests driver qemu_unsupported)

# The executive and the client against a robot that applies only its newest answer: the
# command-limits property judged per robot period on the wire (lock-step, real UDP on loopback).
juggler_add_gtest(juggler_fri_wire_tests
  SOURCES wire_property_test.cpp
  LIBS juggler_fri juggler_core juggler_cfg)
juggler_label_gtest(juggler_fri_wire_tests driver qemu_slow)  # 100,000 cycles
