// The closed loop in simulation on one core: the plant (Simbody and MuJoCo), the camera and the
// control core at 1 kHz, default scenario. Reports each engine's real-time factor (simulated /
// wall seconds, and simulated / the loop thread's CPU seconds, which a loaded machine leaves
// intact), their ratios, and where a cycle's wall time goes: the plant's step, the core step
// (estimator, law, IK, limits, supervisor) and the rest (the executive's own work around them:
// the monitor, the record; the camera's sampling and delivery).
// Run: taskset -c 1 build/release/bin/closed_loop_bench --benchmark_repetitions=3
// --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <time.h>

#include <chrono>
#include <string>

#include "juggler/cfg/config.hpp"
#include "juggler/core/executive.hpp"
#include "juggler/sim/deployment.hpp"

namespace juggler {
namespace {

constexpr double kSimSecondsPerIteration = 5.0;

cfg::Config config_for(sim::Engine engine) {
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  return cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml",
                          {std::string("sim.engine=") + sim::to_string(engine)}, registry);
}

/// One fresh world, 5 s of juggling from the paper's start; the time split of its cycles.
struct LoopRun {
  double sim_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;    // this thread's CPU time: what a shared, loaded machine leaves intact
  double plant_s = 0.0;  // inside Plant::step
  double core_s = 0.0;   // the core steps (the executive's compute_ns)
  std::uint64_t cycles = 0;
};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

LoopRun run_loop(const cfg::Config& c) {
  const sim::SimSettings& settings = cfg::backend_settings<sim::SimSettings>(c);
  sim::SimDeployment deployment(c.robot, settings);
  sim::SimBackend& world = deployment.world();
  core::ExecutiveParams params = cfg::executive_params(c);
  core::Executive exec(c.robot, params, deployment.arm(), deployment.ball(), deployment.clock(),
                       nullptr);
  exec.activate();
  const hal::Nanos end = hal::to_nanos(kSimSecondsPerIteration);
  LoopRun r;
  const std::int64_t plant0 = world.plant.stats().step_wall_ns;
  const double cpu0 = thread_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  while (world.plant.time_ns() < end && exec.cycle() == core::CycleOutcome::kRunning) {
    r.core_s += hal::to_seconds(exec.last_record().compute_ns);
    ++r.cycles;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.cpu_s = thread_cpu_s() - cpu0;
  r.sim_s = hal::to_seconds(world.plant.time_ns());
  r.plant_s = hal::to_seconds(world.plant.stats().step_wall_ns - plant0);
  return r;
}

void report(benchmark::State& st, const std::string& prefix, const LoopRun& total) {
  const double cycles = static_cast<double>(total.cycles);
  st.counters[prefix + "real_time_factor"] = total.sim_s / total.wall_s;
  st.counters[prefix + "cpu_real_time_factor"] = total.sim_s / total.cpu_s;
  st.counters[prefix + "us_per_cycle"] = 1e6 * total.wall_s / cycles;
  st.counters[prefix + "plant_us_per_cycle"] = 1e6 * total.plant_s / cycles;
  st.counters[prefix + "core_us_per_cycle"] = 1e6 * total.core_s / cycles;
  st.counters[prefix + "rest_us_per_cycle"] =
      1e6 * (total.wall_s - total.plant_s - total.core_s) / cycles;
}

void add(LoopRun& total, const LoopRun& r) {
  total.sim_s += r.sim_s;
  total.wall_s += r.wall_s;
  total.cpu_s += r.cpu_s;
  total.plant_s += r.plant_s;
  total.core_s += r.core_s;
  total.cycles += r.cycles;
}

// Both engines in one iteration, one after the other on the same core: their factors and the
// ratio MuJoCo / Simbody.
void BM_ClosedLoopBothEngines(benchmark::State& st) {
  const cfg::Config simbody = config_for(sim::Engine::kSimbody);
  const cfg::Config mujoco = config_for(sim::Engine::kMujoco);
  LoopRun s_total, m_total;
  for (auto _ : st) {
    const LoopRun s = run_loop(simbody);
    const LoopRun m = run_loop(mujoco);
    st.SetIterationTime(s.wall_s + m.wall_s);
    add(s_total, s);
    add(m_total, m);
  }
  report(st, "simbody_", s_total);
  report(st, "mujoco_", m_total);
  st.counters["mujoco_over_simbody"] =
      (m_total.sim_s / m_total.wall_s) / (s_total.sim_s / s_total.wall_s);
  st.counters["mujoco_over_simbody_cpu"] =
      (m_total.sim_s / m_total.cpu_s) / (s_total.sim_s / s_total.cpu_s);
}
BENCHMARK(BM_ClosedLoopBothEngines)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(2);

// The plant alone, holding the home pose with the ball bouncing on the paddle.
void BM_PlantStep(benchmark::State& st) {
  const auto engine = static_cast<sim::Engine>(st.range(0));
  const cfg::Config c = config_for(engine);
  const sim::SimSettings& settings = cfg::backend_settings<sim::SimSettings>(c);
  sim::Plant plant(c.robot, settings.scenario, settings.period_s, c.robot.q_home_rad);
  plant.set_command(c.robot.q_home_rad);
  for (auto _ : st) {
    if (!plant.step()) st.SkipWithError(sim::to_string(plant.fault()));
  }
  st.SetLabel(sim::to_string(engine));
}
BENCHMARK(BM_PlantStep)
    ->Arg(static_cast<int>(sim::Engine::kSimbody))
    ->Arg(static_cast<int>(sim::Engine::kMujoco))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace juggler

BENCHMARK_MAIN();
