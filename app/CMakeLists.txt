# Composition roots: the `juggler` controller (and later `juggler-emulator`).
# juggler_app_core is the deployment-neutral part (run loop, lifecycle, telemetry, metrics, the
# command line); juggler_app adds the registry of the deployments `juggler` runs.
add_library(juggler_app_core STATIC campaign.cpp cli.cpp metrics.cpp realtime.cpp run.cpp telemetry.cpp
  telemetry_log.cpp)
target_include_directories(juggler_app_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_app_core PUBLIC juggler_core juggler_cfg Threads::Threads
  PRIVATE CLI11::CLI11 juggler_warnings)

add_library(juggler_app STATIC deployments.cpp)
target_link_libraries(juggler_app PUBLIC juggler_app_core juggler_sim PRIVATE juggler_warnings)

add_executable(juggler juggler_main.cpp)
target_link_libraries(juggler PRIVATE juggler_app juggler_warnings)
install(TARGETS juggler RUNTIME DESTINATION bin)
