# The allocation-free control core: depends on hal/ and Eigen only, built without exceptions.
add_library(juggler_core STATIC
  src/alloc_guard.cpp
  src/executive.cpp
  src/ik.cpp
  src/kinematics.cpp
  src/estimator.cpp
  src/law.cpp
  src/reach.cpp
  src/learners.cpp
  src/monitor.cpp
  src/supervisor.cpp
)
target_include_directories(juggler_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_core PUBLIC juggler_hal Eigen3::Eigen PRIVATE juggler_warnings)
target_compile_options(juggler_core PRIVATE -fno-exceptions)
