# Closed-loop tests: the real plant and the real core, 60 s of simulated time each.
add_executable(closed_loop_test closed_loop_test.cpp)
target_link_libraries(closed_loop_test PRIVATE juggler_app GTest::gtest GTest::gtest_main juggler_warnings)
target_compile_definitions(closed_loop_test PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(closed_loop_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS integration TIMEOUT 900)

# The binary as a user runs it.
add_test(NAME JugglerCli.SummaryLogPlotAndExitStatuses
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:juggler> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
set_tests_properties(JugglerCli.SummaryLogPlotAndExitStatuses PROPERTIES LABELS integration TIMEOUT 300)

# Data files beside the installed binary, in $JUGGLER_DATA_DIR or --data-dir; never the source tree.
add_test(NAME JugglerDataDir.InstalledBinaryEnvironmentAndOption
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/data_dir_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/data_dir_work)
set_tests_properties(JugglerDataDir.InstalledBinaryEnvironmentAndOption PROPERTIES LABELS integration TIMEOUT 120)
