# The 3D replay page (replay.html) of a run's telemetry; `juggler replay`. The page's template is
# compiled into the binary.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp
  COMMAND ${CMAKE_COMMAND} -DPAGE=${CMAKE_CURRENT_SOURCE_DIR}/src/replay_page.html
          -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/src/replay_page.cpp.in
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_replay_page.cmake
  DEPENDS src/replay_page.html src/replay_page.cpp.in embed_replay_page.cmake
  COMMENT "Embedding the replay page")
add_library(juggler_replay STATIC src/replay.cpp ${CMAKE_CURRENT_BINARY_DIR}/replay_page.cpp)
target_include_directories(juggler_replay PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_replay PUBLIC juggler_cfg juggler_core
  PRIVATE juggler_common yaml-cpp juggler_warnings)
