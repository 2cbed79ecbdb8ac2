# `juggler posture`: the posture whose stroke has the most vertical acceleration, and the capacity
# figures the run's summary reports (docs/posture.md).
add_library(juggler_posture STATIC src/capacity.cpp src/search.cpp)
target_include_directories(juggler_posture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_posture PUBLIC juggler_core Eigen3::Eigen PRIVATE juggler_warnings)

# The command (`juggler posture`) needs the programs' common/ library: not in the cross build.
if(JUGGLER_BUILD_PROGRAMS)
  add_library(juggler_posture_cli STATIC src/posture_main.cpp)
  target_link_libraries(juggler_posture_cli PUBLIC juggler_posture juggler_cfg
    PRIVATE juggler_common CLI11::CLI11 juggler_warnings)
endif()
