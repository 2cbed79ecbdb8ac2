find_package(benchmark REQUIRED)

# One full core step (estimator + law + IK + limits + supervisor) and its parts.
add_executable(core_step_bench core_step_bench.cpp)
target_include_directories(core_step_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(core_step_bench PRIVATE juggler_core juggler_cfg benchmark::benchmark juggler_warnings)
target_compile_definitions(core_step_bench PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The closed loop in simulation: real-time factor, and the plant step alone.
add_executable(closed_loop_bench closed_loop_bench.cpp)
target_link_libraries(closed_loop_bench PRIVATE juggler_core juggler_sim juggler_cfg benchmark::benchmark juggler_warnings)
target_compile_definitions(closed_loop_bench PRIVATE JUGGLER_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# FRI round trip (FriServer <-> FriClient) against a plain UDP ping-pong of the same sizes,
# interleaved in one run on loopback. Not a ctest test: run bin/fri_rtt_bench.
if(TARGET juggler_fri)
  add_executable(fri_rtt_bench fri_rtt_bench.cpp)
  target_link_libraries(fri_rtt_bench PRIVATE juggler_fri CLI11::CLI11 Threads::Threads juggler_warnings)
endif()
