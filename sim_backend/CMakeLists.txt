# The plant (Simbody, the reference, and MuJoCo), camera model, in-process HAL backend and
# lock-step clock; the `sim` deployment.

# The `sim:` config section reader, without Simbody: programs and tests that only validate
# configs link this alone.
add_library(juggler_sim_config STATIC src/sim_config.cpp)
target_include_directories(juggler_sim_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_sim_config PUBLIC juggler_cfg juggler_hal Eigen3::Eigen
  PRIVATE juggler_warnings)

if(NOT JUGGLER_BUILD_PROGRAMS)
  return()  # the config reader only (the cross build: no plant)
endif()

# Simbody 3.7's headers do not compile as C++20 (its index types' comparison operators become
# ambiguous with C++20's reversed operator candidates), so the one translation unit that
# includes them is built as C++17. Its interface (src/plant_engine.hpp) is plain C++17/Eigen.
add_library(juggler_sim_simbody OBJECT src/simbody/plant.cpp)
set_target_properties(juggler_sim_simbody PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(juggler_sim_simbody PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_sim_simbody PUBLIC juggler_hal juggler_core
  PRIVATE SimTKsimbody SimTKmath SimTKcommon juggler_warnings)

# MuJoCo 2.2.2 (Debian libmujoco-dev). Its CMake package names an include directory Debian does
# not ship (libqhull_r), which CMake refuses, so the library is imported here; its header is a
# system header, so its warnings stay out.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
add_library(juggler_mujoco_lib UNKNOWN IMPORTED)
set_target_properties(juggler_mujoco_lib PROPERTIES IMPORTED_LOCATION ${MUJOCO_LIBRARY}
  INTERFACE_SYSTEM_INCLUDE_DIRECTORIES ${MUJOCO_INCLUDE_DIR})

add_library(juggler_sim STATIC
  src/backend.cpp
  src/contact.cpp
  src/deployment.cpp
  src/plant.cpp
  src/mujoco/mjcf.cpp
  src/mujoco/plant.cpp
  src/sim_arm.cpp
  src/sim_camera.cpp
  $<TARGET_OBJECTS:juggler_sim_simbody>
)
target_include_directories(juggler_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_sim PUBLIC juggler_hal juggler_core juggler_sim_config
  PRIVATE SimTKsimbody SimTKmath SimTKcommon juggler_mujoco_lib juggler_warnings)
