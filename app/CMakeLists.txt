# Composition roots: the `juggler` controller (and later `juggler-emulator`).
add_library(juggler_app STATIC metrics.cpp run.cpp telemetry_log.cpp)
target_include_directories(juggler_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_app PUBLIC juggler_core juggler_sim juggler_cfg Threads::Threads
  PRIVATE juggler_warnings)

# The 3D replay page (replay.html): the page's template is compiled into the binary.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/replay_page.html JUGGLER_REPLAY_PAGE)
configure_file(replay_page.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/replay_page.html)
target_sources(juggler_app PRIVATE replay.cpp ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp)
target_link_libraries(juggler_app PRIVATE yaml-cpp)

add_executable(juggler juggler_main.cpp)
target_link_libraries(juggler PRIVATE juggler_app CLI11::CLI11 juggler_warnings)
