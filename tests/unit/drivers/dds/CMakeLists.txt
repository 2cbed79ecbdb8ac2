# tests for drivers/dds. The DDS tests use real Cyclone participants on loopback and run serially
# (they share the machine's loopback DDS traffic and wait on real time).
juggler_add_gtest(dds_sample_check_test SOURCES sample_check_test.cpp LIBS juggler_dds_check)
juggler_add_gtest(dds_state_decimator_test SOURCES state_decimator_test.cpp LIBS juggler_dds_check)

add_executable(dds_loopback_test dds_loopback_test.cpp)
target_link_libraries(dds_loopback_test PRIVATE juggler_dds juggler_core yaml-cpp
  GTest::gtest GTest::gtest_main juggler_warnings)
target_compile_definitions(dds_loopback_test PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(dds_loopback_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit RUN_SERIAL TRUE TIMEOUT 120)

add_executable(dds_interop_test dds_interop_test.cpp)
target_link_libraries(dds_interop_test PRIVATE juggler_dds juggler_core GTest::gtest GTest::gtest_main juggler_warnings)
target_compile_definitions(dds_interop_test PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  JUGGLER_DDS_BALL_TOOL="$<TARGET_FILE:juggler-dds-ball>")
add_dependencies(dds_interop_test juggler-dds-ball)
gtest_discover_tests(dds_interop_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS unit RUN_SERIAL TRUE TIMEOUT 120)

foreach(t dds_sample_check_test dds_state_decimator_test)
  juggler_label_gtest(${t} driver)
endforeach()
# Cyclone's participants start threads: qemu-aarch64 here hangs creating one.
foreach(t dds_loopback_test dds_interop_test)
  juggler_label_gtest(${t} driver qemu_unsupported)
endforeach()

# The interface and tracker-id keys through the real binaries (config errors, configure failure).
if(TARGET juggler AND TARGET juggler-emulator)
  add_test(NAME DdsInterfaceCli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interface_cli_test.sh $<TARGET_FILE:juggler>
            $<TARGET_FILE:juggler-emulator> ${PROJECT_SOURCE_DIR})
  set_tests_properties(DdsInterfaceCli PROPERTIES LABELS unit)
endif()
