# Composition roots: the `juggler` controller (and later `juggler-emulator`).
add_library(juggler_app STATIC metrics.cpp run.cpp telemetry_log.cpp)
target_include_directories(juggler_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_app PUBLIC juggler_core juggler_sim juggler_cfg Threads::Threads
  PRIVATE juggler_warnings)

add_executable(juggler juggler_main.cpp)
target_link_libraries(juggler PRIVATE juggler_app CLI11::CLI11 juggler_warnings)
add_subdirectory(emulator)
