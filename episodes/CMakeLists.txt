# The episode machinery `juggler campaign` and `juggler tune` share: a campaign file (spec), the
# seeded draws and each episode's command line, the process pool with its journal and Ctrl-C guard,
# the results table, its statistics and the resume key; and the campaign command itself.
add_library(juggler_episodes STATIC src/fmt.cpp src/spec.cpp src/draws.cpp src/table.cpp src/stats.cpp
  src/pool.cpp src/resume.cpp src/campaign.cpp)
target_include_directories(juggler_episodes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_episodes PUBLIC juggler_cfg juggler_common
  PRIVATE juggler_summary CLI11::CLI11 juggler_warnings)
# GCC 12 at -O3 reports -Wrestrict on `"literal" + std::string` once it inlines the concatenation
# (GCC bug 105651, a false positive); these files build command lines and messages that way.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(juggler_episodes PRIVATE -Wno-restrict)
endif()
