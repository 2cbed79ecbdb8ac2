# Composition roots: the `juggler` controller and `juggler-emulator` (emulator/).
# juggler_app_core is the deployment-neutral part (run loop, lifecycle, telemetry, metrics, the
# command line); juggler_app adds the registry of the deployments `juggler` runs.
add_library(juggler_app_core STATIC campaign.cpp cmaes.cpp cli.cpp cli_common.cpp csv.cpp interrupts.cpp tune.cpp metrics.cpp modes.cpp realtime.cpp run.cpp telemetry.cpp
  telemetry_log.cpp)
target_include_directories(juggler_app_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_app_core PUBLIC juggler_core juggler_cfg Threads::Threads Eigen3::Eigen
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json juggler_warnings)

add_library(juggler_app STATIC deployments.cpp)
target_link_libraries(juggler_app PUBLIC juggler_app_core juggler_sim juggler_hil PRIVATE juggler_warnings)

# The 3D replay page (replay.html): the page's template is compiled into the binary.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp
  COMMAND ${CMAKE_COMMAND} -DPAGE=${CMAKE_CURRENT_SOURCE_DIR}/replay_page.html
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/replay_page.cpp.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_replay_page.cmake
  DEPENDS replay_page.html replay_page.cpp.in embed_replay_page.cmake
  COMMENT "Embedding the replay page")
target_sources(juggler_app_core PRIVATE replay.cpp ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp)
target_link_libraries(juggler_app_core PRIVATE yaml-cpp)

add_executable(juggler juggler_main.cpp)
target_link_libraries(juggler PRIVATE juggler_app juggler_warnings)
install(TARGETS juggler RUNTIME DESTINATION bin)
add_subdirectory(emulator)
