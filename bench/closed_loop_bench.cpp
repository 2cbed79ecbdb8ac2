// The closed loop in simulation on one core: the Simbody plant, the camera and the control core
// at 1 kHz, default scenario. Reports the real-time factor (simulated / wall seconds).
// Run: build/release/bin/closed_loop_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <chrono>

#include "juggler/cfg/config.hpp"
#include "juggler/core/executive.hpp"
#include "juggler/sim/deployment.hpp"

namespace juggler {
namespace {

constexpr double kSimSecondsPerIteration = 5.0;

cfg::Config default_config() {
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  return cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", {}, registry);
}

// Each iteration: a fresh world, 5 s of juggling from the paper's start.
void BM_ClosedLoop(benchmark::State& st) {
  const cfg::Config c = default_config();
  const sim::SimSettings& settings = cfg::backend_settings<sim::SimSettings>(c);
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : st) {
    sim::SimDeployment deployment(c.robot, settings);
    sim::SimBackend* world = &deployment.world();
    core::ExecutiveParams params = cfg::executive_params(c);
    core::Executive exec(c.robot, params, deployment.arm(), deployment.ball(), deployment.clock(),
                         nullptr);
    exec.activate();
    const hal::Nanos end = hal::to_nanos(kSimSecondsPerIteration);
    const auto t0 = std::chrono::steady_clock::now();
    while (world->plant.time_ns() < end && exec.cycle() == core::CycleOutcome::kRunning) {
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    st.SetIterationTime(wall);
    sim_s += hal::to_seconds(world->plant.time_ns());
    wall_s += wall;
  }
  st.counters["real_time_factor"] = sim_s / wall_s;
  st.counters["us_per_cycle"] = 1e6 * wall_s / (sim_s / settings.period_s);
}
BENCHMARK(BM_ClosedLoop)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

// The plant alone, holding the home pose with the ball bouncing on the paddle.
void BM_PlantStep(benchmark::State& st) {
  const cfg::Config c = default_config();
  const sim::SimSettings& settings = cfg::backend_settings<sim::SimSettings>(c);
  sim::Plant plant(c.robot, settings.scenario, settings.period_s, c.robot.q_home_rad);
  plant.set_command(c.robot.q_home_rad);
  for (auto _ : st) plant.step();
}
BENCHMARK(BM_PlantStep)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace juggler

BENCHMARK_MAIN();
