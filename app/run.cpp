#include "run.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "realtime.hpp"
#include "telemetry.hpp"
#include "replay.hpp"
#include "telemetry_log.hpp"

namespace juggler::app {
namespace {

constexpr double kSettle_s = 10.0;          // hits and flights count after this (README)
constexpr double kProgressWall_s = 0.5;     // terminal refresh
constexpr double kProgressSimNoTty_s = 10.0;

// Ctrl-C (SIGINT) or SIGTERM ends the run at the next cycle boundary, with the summary and logs;
// on a real-time arm the first brakes to rest first, a second aborts at once.
std::atomic<int> g_interrupts{0};
static_assert(std::atomic<int>::is_always_lock_free);  // safe in a signal handler
extern "C" void on_interrupt(int) { g_interrupts.fetch_add(1); }

// Bound on an orderly end's braking and settling beyond the hold it takes (never reached when the
// limiter brakes as it should: the loop then ends at once with a named message).
constexpr double kEndMargin_s = 2.0;

// One line: a backend's message may hold newlines.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

// Runs one lifecycle step of the deployment, turning its exception into a LifecycleError that
// names the backend and the step.
template <class Step>
void lifecycle(const hal::Deployment& d, const char* step, Step&& run_step) {
  try {
    run_step();
  } catch (const std::exception& e) {
    throw LifecycleError(std::string(d.backend()) + ": " + step + " failed: " + one_line(e.what()));
  }
}

// Deactivates what was activated, best effort; returns the first failure ("" if none).
std::string deactivate_all(hal::Deployment& d) {
  std::string first;
  for (hal::Lifecycle* part : {static_cast<hal::Lifecycle*>(&d.ball()),
                               static_cast<hal::Lifecycle*>(&d.arm())}) {
    try {
      part->deactivate();
    } catch (const std::exception& e) {
      if (first.empty()) {
        first = std::string(d.backend()) + ": deactivate failed: " + one_line(e.what());
      }
    }
  }
  return first;
}

}  // namespace

RunResult run(const cfg::Config& config, const cfg::DeploymentRegistry& deployments,
              const RunOptions& options) {
  const cfg::DeploymentEntry* entry = deployments.find(config.deployment);
  if (entry == nullptr || !entry->make) {
    throw LifecycleError(config.deployment + ": build failed: this program cannot run deployment " +
                         config.deployment);
  }
  std::unique_ptr<hal::Deployment> deployment;
  try {
    deployment = entry->make(config);
  } catch (const std::exception& e) {
    throw LifecycleError(config.deployment + ": build failed: " + one_line(e.what()));
  }
  return run_deployment(config, *deployment, options);
}

RunResult run_deployment(const cfg::Config& config, hal::Deployment& deployment,
                         const RunOptions& options) {
  const core::RobotModel& robot = config.robot;
  hal::Arm& arm = deployment.arm();
  hal::BallSource& ball = deployment.ball();
  const hal::Clock& clock = deployment.clock();
  const hal::GroundTruthView* truth = deployment.ground_truth();

  std::vector<hal::TelemetryConsumer*> backend_consumers;
  lifecycle(deployment, "configure", [&] {
    try {
      arm.configure();
      ball.configure();
      backend_consumers = deployment.telemetry_consumers();  // may open a DDS writer
    } catch (...) {
      (void)deactivate_all(deployment);
      throw;
    }
  });
  // The period is the arm's, fixed once it is configured; nothing else keeps a copy.
  const hal::Nanos period_ns = arm.period();
  if (period_ns <= 0) {
    throw LifecycleError(std::string(deployment.backend()) +
                         ": configure failed: the arm reports no send period");
  }
  const double period_s = hal::to_seconds(period_ns);

  const core::ExecutiveParams params = cfg::executive_params(config);  // period: the arm's

  // Telemetry leaves the loop through the sink into a ring, drained by an ordinary thread.
  TelemetryPipeline telemetry(truth, deployment.simulated_time() ? TelemetryMode::kLossless
                                                                 : TelemetryMode::kDropWhenFull);
  std::optional<TelemetryLog> log;
  if (!options.log_dir.empty()) {
    log.emplace(options.log_dir, robot, config.law.center.x(), config.law.center.y(), period_s,
                !deployment.simulated_time());
    telemetry.add(*log);
  }
  for (hal::TelemetryConsumer* c : backend_consumers) telemetry.add(*c);
  for (hal::TelemetryConsumer* c : options.telemetry) telemetry.add(*c);

  core::Executive executive(robot, params, arm, ball, clock, &telemetry);

  const auto cycles = static_cast<std::size_t>(options.duration_s / period_s) + 2;
  MetricsRecorder metrics(robot, period_s, config.law.center.x(), config.law.center.y(),
                          executive.paddle_home_z(), kSettle_s, cycles,
                          config.law.apex_height_m);
  const bool tty = options.progress && isatty(STDERR_FILENO) != 0;
  const hal::Nanos duration_ns = hal::to_nanos(options.duration_s);

  // Ordinary threads first: threads started under the real-time scope would inherit it.
  telemetry.start();
  std::optional<RealtimeScope> realtime;
  if (!deployment.simulated_time()) {  // in simulated time the loop is an ordinary thread
    try {
      realtime.emplace(config.realtime);
    } catch (const std::exception& e) {
      (void)deactivate_all(deployment);
      throw LifecycleError(std::string("realtime: ") + one_line(e.what()));
    }
    for (const std::string& warning : realtime->warnings()) {
      std::fprintf(stderr, "juggler: realtime: %s\n", warning.c_str());
    }

  }
  lifecycle(deployment, "activate", [&] {
    try {
      arm.activate();
      ball.activate();
    } catch (...) {
      (void)deactivate_all(deployment);
      throw;
    }
  });
  if (realtime && realtime->fifo()) {
    // Every helper thread exists now (the deployment's, the telemetry drain): real-time, below
    // the loop, so that load on the machine cannot starve one holding a lock the loop needs.
    for (const std::string& p : make_other_threads_realtime(std::max(1, config.realtime.priority - 40))) {
      std::fprintf(stderr, "juggler: realtime: %s\n", p.c_str());
    }
  }

  g_interrupts.store(0);
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  executive.activate();
  hal::Nanos t_start = clock.now();
  telemetry.set_run_start(t_start);  // the CSV's t_s counts from here, as the summary's times do
  const std::uint64_t allocations_before = core::alloc::count();
  const std::uint64_t plant_allocations_before = core::alloc::exempt_count();
  const auto wall0 = std::chrono::steady_clock::now();
  auto next_draw = wall0;
  double next_line_s = kProgressSimNoTty_s;
  core::CycleOutcome outcome = core::CycleOutcome::kRunning;
  hal::GroundTruth world{};
  StampedJointSpeed joint_speed(period_s);  // the measured joints' speed (no ground truth)
  // On a real-time arm every end that allows motion brakes to rest, holds, and only then stops
  // answering; a scoring verdict never ends such a run. A simulation just stops.
  const bool brakes_at_end = !deployment.simulated_time();
  const double end_limit_s =
      params.supervisor.hold_duration_s + params.supervisor.end_settle_s + kEndMargin_s;
  bool ending = false, aborted = false, end_overran = false;
  std::string mode_at_end;
  hal::Nanos end_requested_ns = 0;
  while (true) {
    const int interrupts = g_interrupts.load(std::memory_order_relaxed);
    if (brakes_at_end && interrupts >= 2) {
      aborted = true;  // the operator's second Ctrl-C: stop answering now
      break;
    }
    if (!ending && (clock.now() - t_start >= duration_ns || interrupts >= 1)) {
      if (!brakes_at_end) break;
      ending = true;
      mode_at_end = core::to_string(executive.mode());
      end_requested_ns = clock.now();
      executive.request_end();
    }
    if (ending && hal::to_seconds(clock.now() - end_requested_ns) > end_limit_s) {
      end_overran = true;
      break;
    }
    outcome = executive.cycle();
    t_start = telemetry.run_start();  // moved back to the first state if it was older
    if (outcome != core::CycleOutcome::kRunning) break;
    if (ending) continue;  // braking to the end: scored up to the end request only
    const hal::CycleRecord& rec = executive.last_record();
    MetricSample s;
    s.t_s = hal::to_seconds(clock.now() - t_start);
    if (truth != nullptr) {
      truth->read(world);
      s.ball_m = world.ball_position_m.map();
      s.hits = world.hits;
      s.in_contact = world.in_contact;
      s.qd_measured = world.qd_measured_rad_s.map();
    } else {
      // No ground truth (a real or emulated arm): score from the estimate, and say so.
      s.ball_m = rec.ball_position_m.map();
      s.ball_known = rec.health != static_cast<std::uint8_t>(core::EstimatorHealth::kNoTrack);
      s.hits = rec.impacts;
      s.qd_measured = joint_speed.update(rec.stamp_ns, rec.q_rad.map());
    }
    s.q_cmd = rec.q_cmd_rad.map();
    s.qd_cmd = rec.qd_cmd_rad_s.map();
    s.core_step_ns = rec.compute_ns;
    const bool dropped = metrics.add(s);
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
    if (dropped && !brakes_at_end) break;  // the verdict is reported; a real arm goes on
  }
  const double end_braking_s = ending ? hal::to_seconds(clock.now() - end_requested_ns) : 0.0;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // Executive::cycle counts whole cycles (await_state to record); the plant exempts itself.
  const std::uint64_t loop_allocations = core::alloc::count() - allocations_before;
  const std::uint64_t plant_allocations = core::alloc::exempt_count() - plant_allocations_before;
  if (tty) std::fputc('\n', stderr);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  // Still real-time while the deployment and telemetry shut down: after a fault, the one-line
  // reason and exit 2 should follow the stop promptly even on a loaded machine.
  const std::string deactivate_error = deactivate_all(deployment);
  telemetry.stop();
  const bool ran_fifo = realtime && realtime->fifo();

  RunResult result;
  result.summary = metrics.finish(wall_s);
  Summary& sum = result.summary;
  sum.deployment = std::string(deployment.backend());
  sum.scored_from_truth = truth != nullptr;
  sum.simulated_time = deployment.simulated_time();
  sum.rt_heap_allocations = loop_allocations;
  sum.plant_heap_allocations = plant_allocations;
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
  sum.final_mode = ending && !executive.faults().any() ? mode_at_end : core::to_string(executive.mode());
  sum.interrupted = g_interrupts.load() > 0;
  sum.extra["periods_rebased"] = static_cast<double>(executive.periods_rebased());
  sum.extra["state_gaps"] = static_cast<double>(executive.state_gaps());
  if (brakes_at_end) {
    // How the run ended on the arm: braked to rest and held (the orderly end), aborted by a second
    // interrupt, or stopped by a fault (its own hold) or the arm's silence.
    sum.extra["end_braking_s"] = end_braking_s;
    sum.extra["ended_at_rest"] = ending && outcome == core::CycleOutcome::kStopped ? 1.0 : 0.0;
    sum.extra["end_aborted"] = aborted ? 1.0 : 0.0;
  }
  const core::EstimatorCounters& ec = executive.estimator().counters();
  sum.extra["estimator_accepted"] = ec.accepted;
  sum.extra["estimator_rejected_outlier"] = ec.rejected_outlier;
  sum.extra["estimator_rejected_out_of_order"] = ec.rejected_out_of_order;
  sum.extra["estimator_impacts"] = ec.impacts;
  sum.extra["estimator_reinitialisations"] = ec.reinitialisations;
  sum.extra["estimator_track_restarts"] = ec.track_restarts;
  const core::RestitutionEstimate& re = executive.estimator().restitution_estimate();
  sum.extra["estimator_restitution"] = re.value;  // what the law's apex regulation used last
  sum.extra["estimator_restitution_online"] = re.online ? 1.0 : 0.0;
  const core::RestitutionCounters& rc = executive.estimator().restitution_learner().counters();
  sum.extra["estimator_restitution_measured"] = rc.measured;
  sum.extra["estimator_restitution_rejected"] = rc.rejected;
  const core::DragEstimate& de = executive.estimator().drag_estimate();
  sum.extra["estimator_drag_per_m"] = de.value_per_m;  // what the flight model and the law used last
  sum.extra["estimator_drag_online"] = de.online ? 1.0 : 0.0;
  const core::DragCounters& dc = executive.estimator().drag_learner().counters();
  sum.extra["estimator_drag_measured"] = dc.measured;
  sum.extra["estimator_drag_rejected"] = dc.rejected;
  sum.extra["estimator_drag_flights_skipped"] = dc.flights_skipped;
  sum.extra["balls_lost"] = executive.supervisor().balls_lost();
  sum.extra["limited_cycles"] = static_cast<double>(executive.limited_cycles());
  sum.extra["alloc_guard_active"] = core::alloc::hooked() ? 1.0 : 0.0;
  sum.extra["realtime_fifo"] = ran_fifo ? 1.0 : 0.0;
  sum.extra["telemetry_recorded"] = static_cast<double>(telemetry.recorded());
  sum.extra["telemetry_dropped"] = static_cast<double>(telemetry.dropped());
  for (const auto& [key, value] : deployment.statistics()) sum.extra[key] = value;

  if (telemetry.dropped() > 0) {
    std::fprintf(stderr, "juggler: %llu telemetry rows were dropped (the writer fell behind)\n",
                 static_cast<unsigned long long>(telemetry.dropped()));
  }
  if (const std::string error = telemetry.consumer_error(); !error.empty()) {
    std::fprintf(stderr, "juggler: telemetry: %s\n", one_line(error).c_str());
  }
  bool replay_written = true;
  if (log) {
    const std::string png = options.log_dir + "/juggle.png";
    try {
      plot(log->csv_path(), png, executive.paddle_home_z(), log->had_truth());
      std::fprintf(stderr, "juggler: wrote %llu rows to %s and the plot %s\n",
                   static_cast<unsigned long long>(log->rows()), log->csv_path().c_str(),
                   png.c_str());
    } catch (const std::exception& e) {
      // The plot is a convenience: its failure is a warning, never a lost summary.
      std::fprintf(stderr, "juggler: warning: no plot: %s (the %llu rows are in %s)\n",
                   one_line(e.what()).c_str(), static_cast<unsigned long long>(log->rows()),
                   log->csv_path().c_str());
    }
    replay_written = write_replay(options.log_dir, config, period_s);
  }

  const bool faulted = executive.faults().any() ||
                       (outcome == core::CycleOutcome::kStopped && !ending) || end_overran;
  if (faulted) {
    result.exit_status = kExitFault;
    // One line for the operator: which faults stopped the arm, in the order of their kinds.
    std::string reason;
    for (std::size_t k = 0; k < core::kFaultKinds; ++k) {
      if (executive.faults().count[k] == 0) continue;
      reason += (reason.empty() ? "" : ", ") +
                std::string(core::to_string(static_cast<core::Fault>(k)));
    }
    if (end_overran) reason += (reason.empty() ? "" : ", ") + std::string("the end's braking overran");
    std::fprintf(stderr, "juggler: stopped in %s: %s\n", core::to_string(executive.mode()),
                 reason.empty() ? "the backend ended the session" : reason.c_str());
    if (executive.faults().has(core::Fault::kArmTimeout)) {
      std::fprintf(stderr,
                   "juggler: the arm stopped answering (arm_timeout): an end without braking, the robot "
                   "was not listening (its controller holds by itself)\n");
    }
    for (const std::string& line : deployment.fault_lines()) {
      std::fprintf(stderr, "juggler: %s\n", one_line(line).c_str());
    }
  } else if (sum.end_reason == EndReason::kNone && !sum.interrupted &&
             executive.estimator().counters().accepted == 0) {
    // A run that reached its end without one ball sample: a verdict, with where it looked.
    sum.end_reason = EndReason::kNoBall;
    sum.time_to_end_s = sum.sim_time_s;
    result.exit_status = kExitDropped;
    std::fprintf(stderr, "juggler: no ball: not one sample accepted in %.1f s from %s\n",
                 sum.sim_time_s, deployment.ball_source_description().c_str());
  } else if (sum.end_reason != EndReason::kNone) {
    result.exit_status = kExitDropped;  // a verdict: a drop, a carry or a stall
  } else if (sum.interrupted) {
    result.exit_status = kExitInterrupted;
  }
  if (aborted) {
    std::fprintf(stderr, "juggler: aborted by a second interrupt: the client stopped answering at once "
                         "(the controller holds by itself)\n");
  }
  if (!deactivate_error.empty()) {
    std::fprintf(stderr, "juggler: %s\n", deactivate_error.c_str());
    if (result.exit_status == kExitOk) result.exit_status = kExitFault;
  }
  if (!replay_written && result.exit_status == kExitOk) result.exit_status = kExitFault;
  realtime.reset();  // real-time to the end: the reason and the exit follow a stop promptly
  return result;
}

}  // namespace juggler::app
