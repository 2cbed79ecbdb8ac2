#include "run.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "juggler/sim/backend.hpp"
#include "telemetry_log.hpp"

namespace juggler::app {
namespace {

constexpr double kSettle_s = 10.0;          // hits and flights count after this (README)
constexpr double kProgressWall_s = 0.5;     // terminal refresh
constexpr double kProgressSimNoTty_s = 10.0;

// Ctrl-C (SIGINT) or SIGTERM ends the run at the next cycle boundary, with the summary and logs.
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted.store(true); }

double max_ratio(const core::Vec7& qd, const core::RobotModel& m) {
  double r = 0.0;
  for (int i = 0; i < core::kJoints; ++i) {
    r = std::max(r, std::abs(qd[i]) / m.joints[static_cast<std::size_t>(i)].qd_max_rad_s);
  }
  return r;
}

}  // namespace

RunResult run_simulation(const cfg::Config& config, const RunOptions& options) {
  if (config.deployment != "sim") {
    throw std::runtime_error("deployment '" + config.deployment + "' is not available yet");
  }
  const core::RobotModel& robot = config.robot;
  const std::unique_ptr<sim::SimBackend> world =
      sim::make_backend(robot, config.scenario, config.control_period_s);
  sim::SimBackend& backend = *world;
  core::Executive executive(robot, cfg::executive_params(config), backend.arm, backend.camera,
                            backend.clock, nullptr);

  std::unique_ptr<TelemetryLog> log;
  if (!options.log_dir.empty()) log = std::make_unique<TelemetryLog>(options.log_dir);

  const auto cycles = static_cast<std::size_t>(options.duration_s / config.control_period_s) + 2;
  MetricsRecorder metrics(robot, config.control_period_s, config.law.center.x(),
                          config.law.center.y(), executive.paddle_home_z(), kSettle_s, cycles);
  const bool tty = options.progress && isatty(STDERR_FILENO) != 0;
  const hal::Nanos end_ns = hal::to_nanos(options.duration_s);

  g_interrupted.store(false);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  executive.activate();
  const std::uint64_t allocations_before = core::alloc::count();
  const std::uint64_t plant_allocations_before = core::alloc::exempt_count();
  const auto wall0 = std::chrono::steady_clock::now();
  auto next_draw = wall0;
  double next_line_s = kProgressSimNoTty_s;
  core::CycleOutcome outcome = core::CycleOutcome::kRunning;
  while (backend.plant.time_ns() < end_ns && !g_interrupted.load(std::memory_order_relaxed)) {
    outcome = executive.cycle();
    if (outcome != core::CycleOutcome::kRunning) break;
    const hal::CycleRecord& rec = executive.last_record();
    const sim::Truth& truth = backend.plant.truth();
    MetricSample s;
    s.t_s = hal::to_seconds(backend.plant.time_ns());
    s.ball_m = truth.ball_position_m;
    s.hits = truth.hits;
    s.q_cmd = rec.q_cmd.map();
    s.qd_cmd = rec.qd_cmd.map();
    s.qd_measured = backend.plant.qdot();
    s.core_step_ns = rec.compute_ns;
    const bool dropped = metrics.add(s);
    if (log) {
      LogRow row{rec, hal::Vec3::from(truth.ball_position_m),
                 std::hypot(truth.ball_position_m.x() - config.law.center.x(),
                            truth.ball_position_m.y() - config.law.center.y()),
                 max_ratio(s.qd_cmd, robot), max_ratio(s.qd_measured, robot), truth.hits};
      log->push(row, true);
    }
    if (options.progress) {
      const auto now = std::chrono::steady_clock::now();
      if (tty && now >= next_draw) {
        next_draw = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(kProgressWall_s));
        std::fprintf(stderr, "\r  t %6.1f / %.0f s  hits %5llu  lateral %.3f m (rms %.3f)  %-16s",
                     s.t_s, options.duration_s, static_cast<unsigned long long>(s.hits),
                     metrics.last_lateral_m(), metrics.lateral_rms_so_far(),
                     core::to_string(executive.mode()));
      } else if (!tty && s.t_s >= next_line_s) {
        next_line_s += kProgressSimNoTty_s;
        std::fprintf(stderr, "  t %6.1f s  hits %5llu  lateral rms %.3f m  %s\n", s.t_s,
                     static_cast<unsigned long long>(s.hits), metrics.lateral_rms_so_far(),
                     core::to_string(executive.mode()));
      }
    }
    if (dropped) break;
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (tty) std::fputc('\n', stderr);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);

  RunResult result;
  result.summary = metrics.finish(wall_s);
  Summary& sum = result.summary;
  // Executive::cycle counts the whole cycle (await_state to record); the plant exempts itself.
  sum.rt_heap_allocations = core::alloc::count() - allocations_before;
  sum.plant_heap_allocations = core::alloc::exempt_count() - plant_allocations_before;
  sum.limit_violations = executive.limit_violations();
  const core::MonitorCounters& mc = executive.monitor().counters();
  sum.extra["monitor_checked"] = static_cast<double>(mc.checked);
  sum.extra["monitor_position"] = static_cast<double>(mc.position);
  sum.extra["monitor_velocity"] = static_cast<double>(mc.velocity);
  sum.extra["monitor_acceleration"] = static_cast<double>(mc.acceleration);
  sum.extra["monitor_non_finite"] = static_cast<double>(mc.non_finite);
  for (std::size_t k = 0; k < core::kFaultKinds; ++k) {
    sum.faults[core::to_string(static_cast<core::Fault>(k))] = executive.faults().count[k];
  }
  sum.final_mode = core::to_string(executive.mode());
  sum.interrupted = g_interrupted.load();
  const core::EstimatorCounters& ec = executive.estimator().counters();
  sum.extra["estimator_accepted"] = ec.accepted;
  sum.extra["estimator_rejected_outlier"] = ec.rejected_outlier;
  sum.extra["estimator_rejected_out_of_order"] = ec.rejected_out_of_order;
  sum.extra["estimator_impacts"] = ec.impacts;
  sum.extra["estimator_reinitialisations"] = ec.reinitialisations;
  sum.extra["balls_lost"] = executive.supervisor().balls_lost();
  sum.extra["limited_cycles"] = static_cast<double>(executive.limited_cycles());
  sum.extra["alloc_guard_active"] = core::alloc::hooked() ? 1.0 : 0.0;

  if (log) {
    const std::uint64_t rows = log->close();
    if (log->dropped() > 0) {
      std::fprintf(stderr, "juggler: %llu telemetry rows were dropped\n",
                   static_cast<unsigned long long>(log->dropped()));
    }
    const std::string png = options.log_dir + "/juggle.png";
    plot(log->csv_path(), png, executive.paddle_home_z());
    std::fprintf(stderr, "juggler: wrote %llu rows to %s and the plot %s\n",
                 static_cast<unsigned long long>(rows), log->csv_path().c_str(), png.c_str());
  }

  if (sum.dropped) {
    result.exit_status = kExitDropped;
  } else if (sum.interrupted) {
    result.exit_status = kExitInterrupted;
  } else if (executive.faults().any() || outcome == core::CycleOutcome::kStopped) {
    result.exit_status = kExitFault;
  }
  return result;
}

}  // namespace juggler::app
