# Config loading and strict validation (yaml-cpp). Start-up only.
file(GLOB JUGGLER_CFG_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(juggler_cfg STATIC ${JUGGLER_CFG_SOURCES})
target_include_directories(juggler_cfg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_cfg PUBLIC juggler_core juggler_sim PRIVATE yaml-cpp juggler_warnings)
target_compile_definitions(juggler_cfg PRIVATE JUGGLER_CFG_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
