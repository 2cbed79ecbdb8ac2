# juggler-latency: the loop's wake-up latency on the FRI socket, as hil and lab run it, printed in
# cyclictest's histogram shape (bench/latency_vs_cyclictest.sh compares the two).
# It uses the loops' real-time set-up (platform/), the FRI client and robot side (drivers/fri)
# and juggler-emulator's pacing (emulator/rt_pacer.hpp) for the sender.
add_library(juggler_latency STATIC wakeup.cpp)
target_include_directories(juggler_latency PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(juggler_latency PUBLIC juggler_cfg juggler_hal
  PRIVATE juggler_platform juggler_fri juggler_emu_faults Threads::Threads juggler_warnings)

add_executable(juggler-latency main.cpp)
target_link_libraries(juggler-latency PRIVATE juggler_latency juggler_common CLI11::CLI11
  nlohmann_json::nlohmann_json juggler_warnings)
install(TARGETS juggler-latency RUNTIME DESTINATION bin)
