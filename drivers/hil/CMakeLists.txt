# The hil and lab deployments: the FRI client and the ball source (DDS or CAN) behind one factory.
# juggler_hil_config: the section reader; juggler_hil: the factory.
add_library(juggler_hil_config STATIC src/hil_config.cpp)
target_include_directories(juggler_hil_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_hil_config PUBLIC juggler_cfg juggler_fri juggler_dds juggler_can
  PRIVATE juggler_can_config juggler_warnings)

add_library(juggler_hil STATIC src/deployment.cpp)
target_link_libraries(juggler_hil PUBLIC juggler_hil_config juggler_fri juggler_dds juggler_can PRIVATE juggler_warnings)
