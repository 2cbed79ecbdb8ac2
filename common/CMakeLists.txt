# What the programs share beside the platform: the command line's common options and usage-error
# handling, the summaries' JSON, CSV, the exit statuses (README "Exit status").
add_library(juggler_common STATIC src/cli.cpp src/csv.cpp src/files.cpp)
target_include_directories(juggler_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_common PUBLIC juggler_cfg nlohmann_json::nlohmann_json
  PRIVATE CLI11::CLI11 juggler_warnings)
