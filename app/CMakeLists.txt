# The composition root of `juggler`. juggler_summary is what a run reports (the summary, its JSON,
# the scores), read back by the episode library; juggler_app_core is the deployment-neutral part
# (run loop, lifecycle, telemetry, the command line with its subcommands campaign, tune and
# replay); juggler_app adds the registry of the deployments `juggler` runs.
add_library(juggler_summary STATIC metrics.cpp)
target_include_directories(juggler_summary PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_summary PUBLIC juggler_core juggler_common PRIVATE juggler_warnings)

add_library(juggler_app_core STATIC cli.cpp run.cpp telemetry.cpp telemetry_log.cpp
  flight_recorder.cpp modes.cpp)
target_include_directories(juggler_app_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_app_core PUBLIC juggler_summary juggler_core juggler_cfg juggler_common
  juggler_platform juggler_episodes juggler_tune juggler_replay juggler_posture_cli Threads::Threads Eigen3::Eigen
  PRIVATE CLI11::CLI11 juggler_warnings)

add_library(juggler_app STATIC deployments.cpp)
target_link_libraries(juggler_app PUBLIC juggler_app_core juggler_sim juggler_hil PRIVATE juggler_warnings)

add_executable(juggler juggler_main.cpp)
target_link_libraries(juggler PRIVATE juggler_app juggler_warnings)
install(TARGETS juggler RUNTIME DESTINATION bin)
