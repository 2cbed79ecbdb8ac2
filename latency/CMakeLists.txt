# juggler-latency: the loop's wake-up latency on the FRI socket, as hil and lab run it, printed in
# cyclictest's histogram shape (bench/latency_vs_cyclictest.sh compares the two).
# It uses the juggler's real-time set-up (app/realtime.hpp), the FRI client and robot side
# (drivers/fri) and juggler-emulator's pacing (app/emulator/rt_pacer.hpp) for the sender.
add_executable(juggler-latency main.cpp wakeup.cpp)
target_link_libraries(juggler-latency PRIVATE juggler_app_core juggler_fri juggler_emu_faults
  CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads juggler_warnings)
install(TARGETS juggler-latency RUNTIME DESTINATION bin)
