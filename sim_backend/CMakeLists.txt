# Simbody plant, camera model, in-process HAL backend and lock-step clock.
# (sources listed by the sim_backend work; see src/)
file(GLOB JUGGLER_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(juggler_sim STATIC ${JUGGLER_SIM_SOURCES})
target_include_directories(juggler_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_sim PUBLIC juggler_hal juggler_core SimTKsimbody SimTKmath SimTKcommon
  PRIVATE juggler_warnings)
