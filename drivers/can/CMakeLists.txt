# The ball tracker over SocketCAN (CAN_RAW): the frame codec and sample assembler (pure, also for
# the fuzzer and the host's unit tests: this machine's kernel has no AF_CAN), the socket, the HAL
# ball source, the publisher, the `can:` config readers and the juggler-can-ball tool.
# The protocol: docs/protocol.md ("The ball over CAN") and cfg/can/ball.dbc.
add_library(juggler_can_codec STATIC src/codec.cpp src/assembler.cpp src/error_frames.cpp)
target_include_directories(juggler_can_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(juggler_can_codec PUBLIC juggler_hal PRIVATE juggler_warnings)

add_library(juggler_can STATIC src/socket.cpp src/ball_source.cpp src/ball_publisher.cpp)
target_link_libraries(juggler_can PUBLIC juggler_can_codec juggler_hal PRIVATE juggler_warnings)

add_executable(juggler-can-ball tools/can_ball_tool.cpp)
target_link_libraries(juggler-can-ball PRIVATE juggler_can juggler_clock juggler_core CLI11::CLI11 juggler_warnings)
install(TARGETS juggler-can-ball RUNTIME DESTINATION bin)

# The `can:` section readers (hil/lab and the emulator), on the cfg tree reader.
add_library(juggler_can_config STATIC src/can_config.cpp)
target_link_libraries(juggler_can_config PUBLIC juggler_can_codec juggler_cfg PRIVATE juggler_warnings)
