#include "run.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>

#include "flight_recorder.hpp"
#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/platform/interrupts.hpp"
#include "juggler/platform/realtime.hpp"
#include "juggler/posture/posture.hpp"
#include "juggler/replay/replay.hpp"
#include "loop_timing.hpp"
#include "modes.hpp"
#include "telemetry.hpp"
#include "telemetry_log.hpp"

namespace juggler::app {
namespace {

constexpr double kSettle_s = 10.0;       // hits and flights count after this (README)
constexpr double kProgressWall_s = 0.5;  // terminal refresh
constexpr double kProgressSimNoTty_s = 10.0;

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

// ---- lifecycle ------------------------------------------------------------------------------

// The deployment's lifecycle as an object: configured when built, activated on request, and
// deactivated once on every path: by deactivate() at an orderly end, else by the destructor (a
// failed step, a throw anywhere after configure). A failed step is a LifecycleError naming the
// backend and the step.
class DeploymentLifecycle {
 public:
  explicit DeploymentLifecycle(hal::Deployment& d) : d_(d) {
    step("configure", [&] {
      d_.arm().configure();
      d_.ball().configure();
      consumers_ = d_.telemetry_consumers();  // may open a DDS writer
    });
    // The period is the arm's, fixed once it is configured; nothing else keeps a copy.
    period_ns_ = d_.arm().period();
    if (period_ns_ <= 0) {
      (void)deactivate();
      throw LifecycleError(std::string(d_.backend()) +
                           ": configure failed: the arm reports no send period");
    }
  }
  ~DeploymentLifecycle() { (void)deactivate(); }
  DeploymentLifecycle(const DeploymentLifecycle&) = delete;
  DeploymentLifecycle& operator=(const DeploymentLifecycle&) = delete;

  void activate() {
    step("activate", [&] {
      d_.arm().activate();
      d_.ball().activate();
    });
  }

  // Deactivates the ball source and the arm, best effort, once; returns the first failure ("" if
  // none, or already done).
  std::string deactivate() {
    if (!up_) return "";
    up_ = false;
    std::string first;
    for (hal::Lifecycle* part :
         {static_cast<hal::Lifecycle*>(&d_.ball()), static_cast<hal::Lifecycle*>(&d_.arm())}) {
      try {
        part->deactivate();
      } catch (const std::exception& e) {
        if (first.empty()) {
          first = std::string(d_.backend()) + ": deactivate failed: " + one_line(e.what());
        }
      }
    }
    return first;
  }

  [[nodiscard]] hal::Nanos period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] const std::vector<hal::TelemetryConsumer*>& consumers() const noexcept {
    return consumers_;
  }

 private:
  template <class Step>
  void step(const char* name, Step&& run_step) {
    try {
      run_step();
    } catch (const std::exception& e) {
      (void)deactivate();
      throw LifecycleError(std::string(d_.backend()) + ": " + name +
                           " failed: " + one_line(e.what()));
    }
  }

  hal::Deployment& d_;
  bool up_ = true;  // something may need deactivating (configure may have half succeeded)
  hal::Nanos period_ns_ = 0;
  std::vector<hal::TelemetryConsumer*> consumers_;
};

// The loop thread's real-time set-up (outside simulated time: there the loop is an ordinary
// thread); a failure to apply it is one line.
void enter_realtime(std::optional<platform::LoopRealtime>& realtime, const cfg::Config& config) {
  try {
    realtime.emplace(config.realtime, "juggler");
  } catch (const std::exception& e) {
    throw LifecycleError(std::string("realtime: ") + one_line(e.what()));
  }
}

// ---- the loop -------------------------------------------------------------------------------

// One cycle as the metrics score it: the world's truth in simulation, else the estimate and the
// measured joints.
MetricSample sample_of(const hal::CycleRecord& rec, double t_s, const hal::GroundTruthView* truth,
                       StampedJointSpeed& joint_speed) {
  MetricSample s;
  s.t_s = t_s;
  if (truth != nullptr) {
    hal::GroundTruth world{};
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
  return s;
}

// Progress on stderr: a line redrawn on a terminal, else a line every 10 s of the run.
class Progress {
 public:
  Progress(bool enabled, double duration_s)
      : enabled_(enabled),
        tty_(enabled && isatty(STDERR_FILENO) != 0),
        duration_s_(duration_s),
        next_draw_(std::chrono::steady_clock::now()) {}
  ~Progress() {
    if (tty_) std::fputc('\n', stderr);
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(const MetricSample& s, const MetricsRecorder& metrics, core::Mode mode) {
    if (!enabled_) return;
    const auto now = std::chrono::steady_clock::now();
    if (tty_ && now >= next_draw_) {
      next_draw_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                             std::chrono::duration<double>(kProgressWall_s));
      std::fprintf(stderr, "\r  t %6.1f / %.0f s  hits %5llu  lateral %.3f m (rms %.3f)  %-16s",
                   s.t_s, duration_s_, static_cast<unsigned long long>(s.hits),
                   metrics.last_lateral_m(), metrics.lateral_rms_so_far(), core::to_string(mode));
    } else if (!tty_ && s.t_s >= next_line_s_) {
      next_line_s_ += kProgressSimNoTty_s;
      std::fprintf(stderr, "  t %6.1f s  hits %5llu  lateral rms %.3f m  %s\n", s.t_s,
                   static_cast<unsigned long long>(s.hits), metrics.lateral_rms_so_far(),
                   core::to_string(mode));
    }
  }

 private:
  bool enabled_, tty_;
  double duration_s_;
  std::chrono::steady_clock::time_point next_draw_;
  double next_line_s_ = kProgressSimNoTty_s;
};

// A loop cycle as the flight recorder keeps it: the cycle's record, or, when the arm was silent
// (no state, nothing sent), the mode and faults after it at the HAL clock's time, every measured
// and commanded value nan.
hal::TelemetryRow flight_row(const core::Executive& executive, bool arrived, hal::Nanos now_ns,
                             hal::Nanos run_start_ns, const hal::GroundTruthView* truth) noexcept {
  hal::TelemetryRow row{};
  row.cycle = executive.last_record();
  if (!arrived) {
    hal::CycleRecord& c = row.cycle;
    const double nan = std::nan("");
    c.stamp_ns = now_ns;
    c.mode = static_cast<std::uint8_t>(executive.mode());
    c.faults = executive.faults().latched;
    c.limit_flags = 0;
    c.observations = 0;
    for (hal::Vec7* v : {&c.q_rad, &c.q_cmd_rad, &c.qd_cmd_rad_s}) v->map().setConstant(nan);
    for (hal::Vec3* v :
         {&c.paddle_position_m, &c.ball_position_m, &c.ball_velocity_mps, &c.observation_m}) {
      v->map().setConstant(nan);
    }
    c.compute_ns = 0;
    c.wake_ns = c.busy_ns = c.answer_ns = -1;
  }
  row.run_start_ns = run_start_ns;
  row.has_truth = truth != nullptr;
  if (truth != nullptr) truth->read(row.truth);
  return row;
}

// What the loop needs and what it leaves: how it ended, and the cost figures of its cycles.
struct Loop {
  core::Executive& executive;
  const hal::Clock& clock;
  TelemetryPipeline& telemetry;
  MetricsRecorder& metrics;
  FlightRecorder* recorder;  // null: none (no --log, no recorder.dir)
  LoopTiming* timing;        // null: not timed (simulated time)
  const hal::GroundTruthView* truth;
  double period_s;
  hal::Nanos duration_ns;
  // On a real-time arm every end that allows motion brakes to rest, holds, and only then stops
  // answering; a scoring verdict never ends such a run. A simulation just stops.
  bool brakes_at_end;
  double end_limit_s;  // the longest an orderly end may brake and settle
};
struct LoopEnd {
  core::CycleOutcome outcome = core::CycleOutcome::kRunning;
  bool ending = false, aborted = false, end_overran = false;
  std::string mode_at_end;  // the mode when the end was requested
  double end_braking_s = 0.0, wall_s = 0.0;
  std::uint64_t loop_allocations = 0, plant_allocations = 0;
};

// Runs the executive until the duration, an interrupt, a verdict (in simulation), STOP or the
// backend's end; on a real-time arm an end first brakes to rest (a second interrupt aborts).
LoopEnd run_loop(const Loop& loop, Progress& progress) {
  core::Executive& executive = loop.executive;
  const hal::Clock& clock = loop.clock;
  LoopEnd end;
  executive.activate();
  hal::Nanos t_start = clock.now();
  loop.telemetry.set_run_start(
      t_start);  // the CSV's t_s counts from here, as the summary's times do
  const std::uint64_t allocations_before = core::alloc::count();
  const std::uint64_t plant_allocations_before = core::alloc::exempt_count();
  const auto wall0 = std::chrono::steady_clock::now();
  StampedJointSpeed joint_speed(loop.period_s);  // the measured joints' speed (no ground truth)
  hal::Nanos end_requested_ns = 0;
  while (true) {
    const int interrupts = platform::InterruptScope::count();
    if (loop.brakes_at_end && interrupts >= 2) {
      end.aborted = true;  // the operator's second Ctrl-C: stop answering now
      break;
    }
    // The run mode's own end (home reached) ends the run as its duration does.
    if (!end.ending && (clock.now() - t_start >= loop.duration_ns || interrupts >= 1 ||
                        executive.goal_reached())) {
      if (!loop.brakes_at_end) break;
      end.ending = true;
      end.mode_at_end = core::to_string(executive.mode());
      end_requested_ns = clock.now();
      executive.request_end();
    }
    if (end.ending && hal::to_seconds(clock.now() - end_requested_ns) > loop.end_limit_s) {
      end.end_overran = true;
      break;
    }
    const std::uint64_t records_before = loop.telemetry.recorded();
    end.outcome = executive.cycle();
    t_start = loop.telemetry.run_start();  // moved back to the first state if it was older
    const bool arrived = loop.telemetry.recorded() != records_before;
    if (arrived && loop.timing != nullptr) loop.timing->add(executive.last_record());
    if (loop.recorder != nullptr) {
      core::alloc::Scope counted;  // the recorder's part of the cycle counts as the loop's
      loop.recorder->record(flight_row(executive, arrived, clock.now(), t_start, loop.truth),
                            arrived);
    }
    if (end.outcome != core::CycleOutcome::kRunning) break;
    if (end.ending) continue;  // braking to the end: scored up to the end request only
    const MetricSample s = sample_of(
        executive.last_record(), hal::to_seconds(clock.now() - t_start), loop.truth, joint_speed);
    const bool dropped = loop.metrics.add(s);
    progress.update(s, loop.metrics, executive.mode());
    // The verdict is reported; a real arm goes on. Only a juggle plays the ball.
    if (dropped && !loop.brakes_at_end && executive.run_mode() == core::RunMode::kJuggle) break;
  }
  end.end_braking_s = end.ending ? hal::to_seconds(clock.now() - end_requested_ns) : 0.0;
  end.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // Executive::cycle counts whole cycles (await_state to record); the plant exempts itself.
  end.loop_allocations = core::alloc::count() - allocations_before;
  end.plant_allocations = core::alloc::exempt_count() - plant_allocations_before;
  return end;
}

// ---- summary and exit status ------------------------------------------------------------------

// What the real-time set-up applied, the loop's timing (real-time arm) and the flight recorder.
void add_loop_figures(Summary& sum, const cfg::Config& config, const platform::RealtimeApplied& rt,
                      const LoopTiming* timing, const FlightRecorder* recorder) {
  using Mode = cfg::RealtimeSettings::Mode;
  const Mode mode = config.realtime.mode;
  sum.names["realtime_mode"] = mode == Mode::kOff ? "off" : mode == Mode::kTry ? "try" : "enforce";
  sum.names["realtime_policy"] = rt.policy;
  sum.extra["realtime_priority"] = rt.priority;
  sum.extra["realtime_cpu"] = rt.cpu;
  sum.extra["realtime_memory_locked"] = rt.memory_locked ? 1.0 : 0.0;
  if (timing != nullptr) {
    for (const auto& [key, value] : timing->figures()) sum.extra[key] = value;
  }
  sum.names["flight_recorder_file"] = recorder != nullptr ? recorder->file() : "";
  if (recorder != nullptr) {
    sum.extra["flight_recorder_cycles"] = static_cast<double>(recorder->cycles());
    sum.extra["flight_recorder_dumps"] = static_cast<double>(recorder->dumps());
    sum.extra["flight_recorder_dump_failures"] = static_cast<double>(recorder->dump_failures());
    sum.extra["flight_recorder_triggers"] = static_cast<double>(recorder->triggers());
    sum.extra["flight_recorder_triggers_dropped"] =
        static_cast<double>(recorder->triggers_dropped());
    sum.extra["flight_recorder_rows_lost"] = static_cast<double>(recorder->rows_lost());
  }
}

// What the operating posture lets the stroke do (docs/posture.md): the least vertical paddle
// acceleration over the stroke at the home pose, with the rest of the task held, inside the joint
// acceleration and torque limits, and the restitution below which no such stroke holds the apex.
void add_posture_figures(Summary& sum, const cfg::Config& config) {
  posture::SearchOptions options;
  options.axis_m = config.law.center;
  options.apex_m = config.law.apex_height_m;
  options.capacity.gravity_mps2 = config.estimator.gravity_mps2;
  const core::Kinematics kin(config.robot);
  const posture::Candidate home =
      posture::figures(config.robot, kin, config.robot.q_home_rad, options);
  sum.extra["stroke_acceleration_capacity_mps2"] = home.a_mps2;
  sum.extra["restitution_floor"] =
      posture::restitution_floor(home.a_mps2, options.capacity.gravity_mps2);
}

Summary summarise(const MetricsRecorder& metrics, const LoopEnd& end,
                  const core::Executive& executive, const hal::Deployment& deployment,
                  const TelemetryPipeline& telemetry, bool ran_fifo) {
  Summary sum = metrics.finish(end.wall_s);
  sum.deployment = std::string(deployment.backend());
  sum.scored_from_truth = deployment.ground_truth() != nullptr;
  sum.simulated_time = deployment.simulated_time();
  sum.rt_heap_allocations = end.loop_allocations;
  sum.plant_heap_allocations = end.plant_allocations;
  sum.limit_violations = executive.limit_violations();
  for (std::size_t k = 0; k < core::kFaultKinds; ++k) {
    sum.faults[core::to_string(static_cast<core::Fault>(k))] = executive.faults().count[k];
  }
  sum.final_mode =
      end.ending && !executive.faults().any() ? end.mode_at_end : core::to_string(executive.mode());
  sum.interrupted = platform::InterruptScope::count() > 0;
  hal::Figures figures;
  hal::append_fields_of(figures, "monitor_", [&](auto&& f) {
    hal::for_each_check_field(executive.monitor().counters(), f);
  });
  const core::BallEstimator& estimator = executive.estimator();
  hal::append_fields(figures, "estimator_", estimator.counters());
  hal::append_fields(figures, "estimator_restitution_", estimator.restitution_learner().counters());
  hal::append_fields(figures, "estimator_drag_", estimator.drag_learner().counters());
  hal::append_fields(figures, "estimator_radius_", estimator.radius_learner().counters());
  for (const auto& [key, value] : figures) sum.extra[key] = value;
  sum.extra["periods_rebased"] = static_cast<double>(executive.periods_rebased());
  sum.extra["state_gaps"] = static_cast<double>(executive.state_gaps());
  sum.extra["arm_wait_timeouts"] = static_cast<double>(executive.timeouts());
  if (!deployment.simulated_time()) {
    // How the run ended on the arm: braked to rest and held (the orderly end), aborted by a second
    // interrupt, or stopped by a fault (its own hold) or the arm's silence.
    sum.extra["end_braking_s"] = end.end_braking_s;
    sum.extra["ended_at_rest"] =
        end.ending && end.outcome == core::CycleOutcome::kStopped ? 1.0 : 0.0;
    sum.extra["end_aborted"] = end.aborted ? 1.0 : 0.0;
  }
  const core::RestitutionEstimate& re = estimator.restitution_estimate();
  sum.extra["estimator_restitution"] = re.value;  // what the law's apex regulation used last
  sum.extra["estimator_restitution_online"] = re.online ? 1.0 : 0.0;
  const core::DragEstimate& de = estimator.drag_estimate();
  sum.extra["estimator_drag_per_m"] =
      de.value_per_m;  // what the flight model and the law used last
  sum.extra["estimator_drag_online"] = de.online ? 1.0 : 0.0;
  const core::RadiusEstimate& ra = estimator.radius_estimate();
  sum.extra["estimator_ball_radius_m"] = ra.value_m;  // what the impact prediction and law used
  sum.extra["estimator_radius_online"] = ra.online ? 1.0 : 0.0;
  sum.extra["balls_lost"] = executive.supervisor().balls_lost();
  sum.extra["limited_cycles"] = static_cast<double>(executive.limited_cycles());
  sum.extra["reach_centre_m"] = executive.reach().centre_m();
  sum.extra["reach_rim_m"] = executive.reach().rim_m();
  sum.extra["unreachable_balls"] = static_cast<double>(executive.unreachable_balls());
  sum.extra["rim_intercept_cycles"] = static_cast<double>(executive.rim_intercept_cycles());
  sum.extra["alloc_guard_active"] = core::alloc::hooked() ? 1.0 : 0.0;
  sum.extra["realtime_fifo"] = ran_fifo ? 1.0 : 0.0;
  sum.extra["telemetry_recorded"] = static_cast<double>(telemetry.recorded());
  sum.extra["telemetry_dropped"] = static_cast<double>(telemetry.dropped());
  for (const auto& [key, value] : deployment.statistics()) sum.extra[key] = value;
  report_run_mode(sum, executive);
  return sum;
}

// The telemetry's losses, then the CSV's plot and the replay page; false when the replay page
// could not be written (the plot is a convenience: its failure is a warning).
bool report_telemetry(const TelemetryPipeline& telemetry, const TelemetryLog* log,
                      const RunOptions& options, const cfg::Config& config, double paddle_home_z_m,
                      double period_s) {
  if (telemetry.dropped() > 0) {
    std::fprintf(stderr, "juggler: %llu telemetry rows were dropped (the writer fell behind)\n",
                 static_cast<unsigned long long>(telemetry.dropped()));
  }
  if (const std::string error = telemetry.consumer_error(); !error.empty()) {
    std::fprintf(stderr, "juggler: telemetry: %s\n", one_line(error).c_str());
  }
  if (log == nullptr) return true;
  const std::string png = options.log_dir + "/juggle.png";
  try {
    plot(log->csv_path(), png, paddle_home_z_m, log->had_truth());
    std::fprintf(stderr, "juggler: wrote %llu rows to %s and the plot %s\n",
                 static_cast<unsigned long long>(log->rows()), log->csv_path().c_str(),
                 png.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler: warning: no plot: %s (the %llu rows are in %s)\n",
                 one_line(e.what()).c_str(), static_cast<unsigned long long>(log->rows()),
                 log->csv_path().c_str());
  }
  return replay::write_replay(options.log_dir, config, period_s);
}

// The one line of a ball refused as unreachable.
std::string unreachable_line(const core::Executive& executive) {
  const core::PaddleReach& r = executive.reach();
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "unreachable ball: predicted to land %.3f m from the base axis, beyond the paddle "
                "rim's reach of %.3f m (centre %.3f m + radius %.3f m at its home height %.3f m); "
                "not juggled at",
                executive.unreachable_landing_m(), r.rim_m(), r.centre_m(), r.radius_m, r.home_z_m);
  return buf;
}

// The exit status (juggler/common/exit_codes.hpp), with its one-line reasons on stderr; a run that
// never saw a ball gets its verdict here (`sum`'s end reason).
int exit_status_of(Summary& sum, const LoopEnd& end, const core::Executive& executive,
                   const hal::Deployment& deployment, const std::string& deactivate_error,
                   bool replay_written) {
  int status = common::kExitOk;
  const bool faulted = executive.faults().any() ||
                       (end.outcome == core::CycleOutcome::kStopped && !end.ending) ||
                       end.end_overran;
  if (faulted) {
    status = common::kExitFault;
    // One line for the operator: which faults stopped the arm, in the order of their kinds.
    std::string reason;
    for (std::size_t k = 0; k < core::kFaultKinds; ++k) {
      if (executive.faults().count[k] == 0) continue;
      reason +=
          (reason.empty() ? "" : ", ") + std::string(core::to_string(static_cast<core::Fault>(k)));
    }
    if (end.end_overran)
      reason += (reason.empty() ? "" : ", ") + std::string("the end's braking overran");
    std::fprintf(stderr, "juggler: stopped in %s: %s\n", core::to_string(executive.mode()),
                 reason.empty() ? "the backend ended the session" : reason.c_str());
    if (executive.faults().has(core::Fault::kArmTimeout)) {
      std::fprintf(
          stderr,
          "juggler: the arm stopped answering (arm_timeout): an end without braking, the robot "
          "was not listening (its controller holds by itself)\n");
    }
    for (const std::string& line : deployment.fault_lines()) {
      std::fprintf(stderr, "juggler: %s\n", one_line(line).c_str());
    }
    for (const std::string& line : refusal_lines(executive)) {
      std::fprintf(stderr, "juggler: %s\n", line.c_str());
    }
  } else if (const auto not_home = home_not_reached(sum, executive)) {
    status = common::kExitDropped;  // the mode's verdict
    std::fprintf(stderr, "juggler: %s\n", not_home->c_str());
  } else if (executive.run_mode() == core::RunMode::kJuggle && sum.end_reason == EndReason::kNone &&
             !sum.interrupted && executive.estimator().counters().accepted == 0) {
    // A run that reached its end without one ball sample: a verdict, with where it looked.
    sum.end_reason = EndReason::kNoBall;
    sum.time_to_end_s = sum.sim_time_s;
    status = common::kExitDropped;
    std::fprintf(stderr, "juggler: no ball: not one sample accepted in %.1f s from %s\n",
                 sum.sim_time_s, deployment.ball_source_description().c_str());
  } else if (sum.end_reason != EndReason::kNone) {
    status = common::kExitDropped;  // a verdict: a drop, a carry or a stall
    if (sum.end_reason == EndReason::kDropped && executive.ball_refused()) {
      // Never juggled at: the drop is the refusal's, not the law's.
      sum.end_reason = EndReason::kUnreachable;
      std::fprintf(stderr, "juggler: %s\n", unreachable_line(executive).c_str());
    }
  } else if (sum.interrupted) {
    status = common::kExitInterrupted;
  }
  if (end.aborted) {
    std::fprintf(stderr,
                 "juggler: aborted by a second interrupt: the client stopped answering at once "
                 "(the controller holds by itself)\n");
  }
  if (!deactivate_error.empty()) {
    std::fprintf(stderr, "juggler: %s\n", deactivate_error.c_str());
    if (status == common::kExitOk) status = common::kExitFault;
  }
  if (!replay_written && status == common::kExitOk) status = common::kExitFault;
  return status;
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
  DeploymentLifecycle lifecycle(deployment);  // configured; deactivated on every path from here
  const double period_s = hal::to_seconds(lifecycle.period_ns());
  const core::ExecutiveParams params = cfg::executive_params(config);  // period: the arm's

  DumpSignalScope dump_signal;  // SIGUSR1: a flight-recorder dump, never the default (an exit)
  OperationModeLog operation_mode_log(config.mode.mode);  // outlives the pipeline below
  // Telemetry leaves the loop through the sink into a ring, drained by an ordinary thread.
  TelemetryPipeline telemetry(deployment.ground_truth(), deployment.simulated_time()
                                                             ? TelemetryMode::kLossless
                                                             : TelemetryMode::kDropWhenFull);
  std::optional<TelemetryLog> log;
  if (!options.log_dir.empty()) {
    log.emplace(options.log_dir, robot, config.law.center.x(), config.law.center.y(), period_s,
                !deployment.simulated_time());
    telemetry.add(*log);
  }
  for (hal::TelemetryConsumer* c : lifecycle.consumers()) telemetry.add(*c);
  if (!deployment.simulated_time()) telemetry.add(operation_mode_log);  // not a simulation's
  for (hal::TelemetryConsumer* c : options.telemetry) telemetry.add(*c);

  core::Executive executive(robot, params, deployment.arm(), deployment.ball(), deployment.clock(),
                            &telemetry);
  const auto cycles = static_cast<std::size_t>(options.duration_s / period_s) + 2;
  MetricsRecorder metrics(robot, period_s, config.law.center.x(), config.law.center.y(),
                          executive.paddle_home_z(), kSettle_s, cycles, config.law.apex_height_m);

  // The flight recorder: dumps go to recorder.dir, else the --log directory, else nowhere.
  const std::string recorder_dir =
      !config.recorder.dir.empty() ? config.recorder.dir : options.log_dir;
  std::optional<FlightRecorder> recorder;
  std::optional<LoopTiming> timing;
  if (!deployment.simulated_time()) timing.emplace(lifecycle.period_ns());

  // Ordinary threads first: threads started under the real-time scope would inherit it.
  if (!recorder_dir.empty()) {
    recorder.emplace(static_cast<std::size_t>(config.recorder.cycles), recorder_dir, robot,
                     config.law.center.x(), config.law.center.y(), period_s,
                     !deployment.simulated_time());
  }
  telemetry.start();
  // Real-time to the end: the reason and the exit follow a stop promptly even on a loaded machine.
  std::optional<platform::LoopRealtime> realtime;
  if (!deployment.simulated_time()) enter_realtime(realtime, config);
  lifecycle.activate();
  // Every helper thread exists now (the deployment's, the telemetry drain): real-time, below the
  // loop, so that load on the machine cannot starve one holding a lock the loop needs.
  if (realtime) realtime->promote_helper_threads();

  const Loop loop{
      executive,
      deployment.clock(),
      telemetry,
      metrics,
      recorder ? &*recorder : nullptr,
      timing ? &*timing : nullptr,
      deployment.ground_truth(),
      period_s,
      hal::to_nanos(options.duration_s),
      !deployment.simulated_time(),
      params.supervisor.hold_duration_s + params.supervisor.end_settle_s + kEndMargin_s};
  LoopEnd end;
  {
    platform::InterruptScope interrupts;
    Progress progress(options.progress, options.duration_s);
    end = run_loop(loop, progress);
  }
  // Still real-time while the deployment and telemetry shut down.
  const std::string deactivate_error = lifecycle.deactivate();
  telemetry.stop();
  if (recorder) recorder->stop();  // the dumps still queued (the end's STOP) are written

  RunResult result;
  result.summary =
      summarise(metrics, end, executive, deployment, telemetry, realtime && realtime->fifo());
  add_loop_figures(result.summary, config,
                   realtime ? realtime->applied() : platform::RealtimeApplied{},
                   timing ? &*timing : nullptr, recorder ? &*recorder : nullptr);
  add_posture_figures(result.summary, config);
  if (DumpSignalScope::count() > 0 && !recorder) {
    std::fprintf(stderr,
                 "juggler: flight recorder: %d SIGUSR1 ignored (no --log directory or "
                 "recorder.dir to dump to)\n",
                 DumpSignalScope::count());
  }
  const bool replay_written = report_telemetry(telemetry, log ? &*log : nullptr, options, config,
                                               executive.paddle_home_z(), period_s);
  result.exit_status =
      exit_status_of(result.summary, end, executive, deployment, deactivate_error, replay_written);
  return result;
}

}  // namespace juggler::app
