# `juggler tune`: CMA-ES over the law's gains, each candidate scored on campaign episodes (the
# episode library runs them).
add_library(juggler_tune STATIC src/tune.cpp src/cmaes.cpp)
target_include_directories(juggler_tune PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_tune PUBLIC juggler_episodes juggler_cfg Eigen3::Eigen
  PRIVATE juggler_common CLI11::CLI11 juggler_warnings)
