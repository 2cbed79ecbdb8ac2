#include "emulator/emulator.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "emulator/ball_faults.hpp"
#include "emulator/fri_tap.hpp"
#include "emulator/quality_fault.hpp"
#include "emulator/rt_pacer.hpp"
#include "emulator/world.hpp"
#include "juggler/can/ball_publisher.hpp"
#include "juggler/common/json.hpp"
#include "juggler/dds/ball_publisher.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/fri/send_period.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/platform/interrupts.hpp"
#include "juggler/platform/monotonic_clock.hpp"
#include "juggler/platform/realtime.hpp"

namespace juggler::emu {

namespace {

// The arm stands at its home pose, at rest (EmulatorConfig::ball_release_home_tolerance_rad).
bool arm_ready_for_ball(const sim::Plant& plant, const EmulatorConfig& config) {
  const double tol = config.ball_release_home_tolerance_rad;
  if (tol < 0.0) return true;
  const core::Vec7 off = plant.q() - config.robot.q_home_rad;
  return off.cwiseAbs().maxCoeff() <= tol && plant.qdot().cwiseAbs().maxCoeff() <= 0.05;
}

/// One spinning thread per online CPU at SCHED_IDLE (below every other thread), pinned to it, so
/// that no CPU halts while the loop runs (EmulatorConfig::keep_cpus_awake).
class CpuWaker {
 public:
  CpuWaker() {
    const long cpus = ::sysconf(_SC_NPROCESSORS_ONLN);
    for (long c = 0; c < cpus; ++c) {
      threads_.emplace_back([this, c] {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET(static_cast<int>(c), &set);
        (void)::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
        sched_param p{};
        (void)::sched_setscheduler(0, SCHED_IDLE, &p);
        while (!stop_.load(std::memory_order_relaxed)) {
#if defined(__x86_64__) || defined(__i386__)
          __builtin_ia32_pause();  // spin politely (the other hyperthread, power)
#endif
        }
      });
    }
  }
  ~CpuWaker() {
    stop_.store(true);
    for (auto& t : threads_) t.join();
  }
  CpuWaker(const CpuWaker&) = delete;
  CpuWaker& operator=(const CpuWaker&) = delete;

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

constexpr const char* kSessionNames[] = {"IDLE", "MONITORING_WAIT", "MONITORING_READY",
                                         "COMMANDING_WAIT", "COMMANDING_ACTIVE"};
constexpr const char* kQualityNames[] = {"POOR", "FAIR", "GOOD", "EXCELLENT"};
const char* name(fri::Session s) { return kSessionNames[static_cast<int>(s)]; }
const char* name(fri::Quality q) { return kQualityNames[static_cast<int>(q)]; }

fri::Joints to_joints(const Eigen::Matrix<double, 7, 1>& v) {
  fri::Joints j{};
  for (int i = 0; i < 7; ++i) j[static_cast<std::size_t>(i)] = v[i];
  return j;
}

core::Vec7 to_vec(const fri::Joints& j) {
  core::Vec7 v;
  for (int i = 0; i < 7; ++i) v[i] = j[static_cast<std::size_t>(i)];
  return v;
}

}  // namespace

namespace {

// One run of the emulator, cut along its seams: built (the plant, the FRI server and its fault
// tap, the ball's publisher: communication up), then run() paces the loop in real time; each
// period waits for its deadline taking answers, serves the monitoring message, watches the
// session, steps the plant and publishes the ball; the end shuts down and summarises.
class EmulatorRun {
 public:
  EmulatorRun(const EmulatorConfig& config, const EmulatorOptions& options)
      : config_(config),
        options_(options),
        period_ns_(fri::send_period_ns(config.fri.send_period_s)),
        period_s_(hal::to_seconds(period_ns_)),
        poll_ns_(hal::to_nanos(config.poll_interval_s)),
        end_ns_(options.duration_s > 0.0 ? hal::to_nanos(options.duration_s) : -1),
        world_(config.robot, config.world.scenario, period_ns_, config.start_q_rad),
        server_(config.fri, clock_),
        tap_(config.fri_to_client, config.fri_to_robot, config.seed, clock_, config.fri_junk),
        ball_faults_(config.ball_faults, config.seed * 31 + 7),
        pacer_(period_ns_) {
    if (!tap_.transparent()) server_.set_wire_tap(&tap_);
    if (config.ball_transport == hil::BallTransport::kCan) {
      can_publisher_ = std::make_unique<can::CanBallPublisher>(config.can);
      can_publisher_->configure();
    } else if (config.dds_enabled) {
      publisher_ = std::make_unique<dds::DdsBallPublisher>(config.dds);
      publisher_->configure();
    }
    server_.open(to_joints(config.start_q_rad));
    ball_released_ = config.ball_release_after_s < 0.0;
    if (ball_released_) sum_.ball_released_s = 0.0;
    sum_.axis_delta_slack = config.fri.delta_slack;
    sum_.axis_delta_stops.reserve(4);
  }

  EmulatorSummary run() {
    // The loop thread runs real-time from here (DDS's threads, created above, stay ordinary, then
    // go below the loop).
    std::optional<platform::LoopRealtime> realtime;
    realtime.emplace(config_.realtime, "juggler-emulator");
    realtime->promote_helper_threads();
    std::optional<CpuWaker> waker;  // after the promotion above: the spinners stay SCHED_IDLE
    if (config_.keep_cpus_awake) waker.emplace();
    platform::InterruptScope interrupts;

    start_ns_ = pacer_.start();
    tap_.attach(server_, start_ns_);
    session_ = server_.session();
    quality_ = server_.quality();
    bool failed = false;
    for (;;) {
      const hal::Nanos deadline = pacer_.next_deadline_ns();
      if (platform::InterruptScope::count() > 0) {
        sum_.interrupted = true;
        break;
      }
      if (end_ns_ >= 0 && deadline - start_ns_ > end_ns_) break;
      wait_for(deadline);
      const double t = hal::to_seconds(deadline - start_ns_);
      serve_monitor(deadline);
      report_axis_delta_stop(t);
      follow_session(t, deadline);
      try {
        step_plant(t, deadline);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "juggler-emulator: the plant failed: %s\n", e.what());
        failed = true;
        break;
      }
      publish_ball();
    }
    const hal::Nanos stop_ns = clock_.now();
    interrupts.restore();
    waker.reset();
    realtime.reset();
    server_.close();
    if (publisher_) publisher_->shutdown();
    if (can_publisher_) can_publisher_->shutdown();
    summarise(stop_ns);
    if (failed) throw std::runtime_error("the plant failed (see above)");
    return sum_;
  }

 private:
  // Until the deadline: take answers as they arrive (the quality model times them) and send
  // held-back monitoring messages when due.
  void wait_for(hal::Nanos deadline) {
    for (;;) {
      (void)server_.poll_answers();
      (void)tap_.release();
      const hal::Nanos now = clock_.now();
      if (now >= deadline) break;
      const hal::Nanos wake = std::min({deadline, tap_.next_release_ns(), now + poll_ns_});
      sleep_until_ns(wake);
    }
    (void)pacer_.wait();
    (void)server_.poll_answers();
    (void)tap_.release();
  }

  void serve_monitor(hal::Nanos deadline) {
    // The injected quality fault: FAIR (at most) inside its window.
    const bool fair_window = in_fair_window(config_.fri_quality, deadline - start_ns_);
    if (fair_window) ++fair_window_periods_;
    server_.set_quality_ceiling(fair_window ? fri::Quality::kFair : fri::Quality::kExcellent);

    // The robot's sample: the plant now, stamped with this deadline on CLOCK_MONOTONIC. One failed
    // send is the link's problem (counted by the server), not the emulator's.
    fri::RobotSnapshot snapshot;
    snapshot.q = to_joints(world_.plant().q());
    snapshot.tau = to_joints(world_.plant().tau());
    snapshot.stamp_ns = deadline;
    (void)server_.send_monitor(snapshot);
  }

  // Answers are judged as they arrive (poll_answers); a stop is reported in the period it is seen.
  void report_axis_delta_stop(double t) {
    if (server_.counters().illegal_axis_delta <= stops_seen_) return;
    stops_seen_ = server_.counters().illegal_axis_delta;
    const fri::AxisDeltaVerdict& v = server_.last_illegal_axis_delta();
    sum_.axis_delta_stops.push_back({t, v.position, v.velocity, v.acceleration, v.velocity_ratio,
                                     v.velocity_joint, v.acceleration_ratio, v.acceleration_joint,
                                     v.position_joint});
    if (options_.quiet) return;
    std::fprintf(stderr,
                 "juggler-emulator: t %8.3f s  illegal axis delta (%s%s%s): velocity %.3f of "
                 "the limit (A%d), acceleration %.3f (A%d)%s\n",
                 t, v.position ? "position " : "", v.velocity ? "velocity " : "",
                 v.acceleration ? "acceleration" : "", v.velocity_ratio, v.velocity_joint,
                 v.acceleration_ratio, v.acceleration_joint,
                 v.position ? (std::string(", A") + std::to_string(v.position_joint) +
                               " beyond its position limit")
                                  .c_str()
                            : "");
  }

  // The session and quality as the server has them now: a change is an event; each entry into
  // COMMANDING_ACTIVE takes the ball out of play for its release; time is counted per state.
  void follow_session(double t, hal::Nanos deadline) {
    const fri::Session now_session = server_.session();
    const fri::Quality now_quality = server_.quality();
    if (session_ == fri::Session::kCommandingActive) {
      for (int j = 0; j < 7; ++j) {
        const auto k = static_cast<std::size_t>(j);
        span_moved_ =
            std::max(span_moved_, std::abs(server_.commanded_position()[k] - span_start_[k]));
      }
    }
    if (now_session != session_) {
      const fri::FriServer::LinkStats& ls = server_.link_stats();
      sum_.events.push_back({t, hal::to_seconds(deadline), name(session_), name(now_session),
                             name(now_quality), ls.miss, ls.latency, ls.jitter,
                             ls.consecutive_misses,
                             session_ == fri::Session::kCommandingActive ? span_moved_ : 0.0});
      if (now_session == fri::Session::kCommandingActive) {
        span_start_ = server_.commanded_position();
        span_moved_ = 0.0;
      }
      if (!options_.quiet) {
        std::fprintf(stderr,
                     "juggler-emulator: t %8.3f s  %s -> %s (quality %s: miss %.2f, latency "
                     "%.2f, jitter %.2f of the period, %d consecutive misses)\n",
                     t, name(session_), name(now_session), name(now_quality), ls.miss, ls.latency,
                     ls.jitter, ls.consecutive_misses);
      }
      if (now_session == fri::Session::kCommandingActive) {
        if (sum_.first_commanding_active_s < 0.0) sum_.first_commanding_active_s = t;
        // One ball per session: each COMMANDING_ACTIVE entry takes the ball out of play (unseen)
        // and releases it at its start after the delay, wherever the last session left it.
        if (config_.ball_release_after_s >= 0.0) {
          ball_released_ = false;
          release_at_ns_ = deadline + hal::to_nanos(config_.ball_release_after_s);
          ball_low_since_ns_ = -1;
        }
      }
      session_ = now_session;
    }
    quality_ = now_quality;
    sum_.time_in_session_s[static_cast<int>(session_)] += period_s_;
    sum_.time_in_quality_s[static_cast<int>(quality_)] += period_s_;
  }

  // The plant follows the interpolator (the client's command while commanding, else held). Until
  // it is released the ball falls unseen beside the paddle; at the release it is put back at its
  // start (one integrator restart). Throws when the plant fails.
  void step_plant(double t, hal::Nanos deadline) {
    const sim::BallParams& ball = config_.world.scenario.ball;
    if (!ball_released_ && release_at_ns_ >= 0 && deadline >= release_at_ns_ &&
        arm_ready_for_ball(world_.plant(), config_)) {
      ball_released_ = true;
      if (sum_.ball_released_s < 0.0) sum_.ball_released_s = t;
      sum_.ball_releases_s.push_back(t);
      world_.place_ball(ball.start_position_m, ball.start_velocity_mps);
      if (!options_.quiet) std::fprintf(stderr, "juggler-emulator: t %8.3f s  ball released\n", t);
    }
    // A ball lying low for long enough is thrown in again.
    if (ball_released_ && config_.reserve_ball_after_s > 0.0) {
      if (world_.plant().truth().ball_position_m.z() >= config_.reserve_below_m) {
        ball_low_since_ns_ = -1;
      } else if (ball_low_since_ns_ < 0) {
        ball_low_since_ns_ = deadline;
      } else if (deadline - ball_low_since_ns_ >= hal::to_nanos(config_.reserve_ball_after_s)) {
        world_.place_ball(ball.start_position_m, ball.start_velocity_mps);
        ball_low_since_ns_ = -1;
        sum_.ball_served_s.push_back(t);
        sum_.plant_hits_at_last_serve = world_.plant().truth().hits;
        if (!options_.quiet)
          std::fprintf(stderr, "juggler-emulator: t %8.3f s  ball served again\n", t);
      }
    }
    const std::uint64_t hits_before = world_.plant().truth().hits;
    world_.step(to_vec(server_.commanded_position()));
    if (world_.plant().truth().hits > hits_before) sum_.hit_times_s.push_back(t);
    const core::Vec7& qdot = world_.plant().qdot();
    sum_.plant_max_excursion_rad =
        std::max(sum_.plant_max_excursion_rad,
                 (world_.plant().q() - config_.start_q_rad).cwiseAbs().maxCoeff());
    for (int j = 0; j < 7; ++j) {
      const double ratio =
          std::abs(qdot[j]) / config_.robot.joints[static_cast<std::size_t>(j)].qd_max_rad_s;
      if (ratio > sum_.max_joint_velocity_ratio) {
        sum_.max_joint_velocity_ratio = ratio;
        sum_.max_joint_velocity_joint = j + 1;
      }
    }
  }

  // The tracker: camera samples due now, through the ball faults, onto CLOCK_MONOTONIC (plant
  // time p corresponds to start + period + p + the missed periods so far).
  void publish_ball() {
    const hal::Nanos plant_to_mono =
        start_ns_ + period_ns_ + static_cast<hal::Nanos>(pacer_.stats().missed) * period_ns_;
    const int n = world_.poll_ball(balls_);
    for (int i = 0; i < n; ++i) {
      hal::BallObservation obs = balls_[static_cast<std::size_t>(i)];
      if (!ball_released_) {
        ++ball_held_back_;
        continue;
      }
      if (!ball_faults_.apply(obs)) continue;
      if (can_publisher_) {
        publish_can(obs, plant_to_mono);
      } else if (publisher_) {
        publish_dds(obs, plant_to_mono);
      }
    }
  }

  // A CAN tracker shares no clock with the juggler: it sends the sample's age at send.
  void publish_can(const hal::BallObservation& obs, hal::Nanos plant_to_mono) {
    if (ball_faults_.stats().restarts > can_restarts_seen_) {
      can_restarts_seen_ = ball_faults_.stats().restarts;
      can_publisher_->set_next_counter(0);
    }
    can::TrackerSample sample;
    for (int k = 0; k < 3; ++k) sample.position_m[k] = obs.position_m[static_cast<std::size_t>(k)];
    sample.age_ns = clock_.now() -
                    (obs.capture_stamp_ns + ball_faults_.tracker_clock_offset_ns() + plant_to_mono);
    sample.sigma_m = static_cast<double>(obs.sigma_m);
    sample.quality_pct = 100;
    count_publish(can_publisher_->publish(sample));
  }

  void publish_dds(const hal::BallObservation& obs, hal::Nanos plant_to_mono) {
    dds::RawBallSample sample{};
    sample.capture_ns = obs.capture_stamp_ns + plant_to_mono;
    sample.seq = obs.seq;
    for (int k = 0; k < 3; ++k) sample.position_m[k] = obs.position_m[static_cast<std::size_t>(k)];
    sample.sigma_m = obs.sigma_m;
    count_publish(publisher_->publish(sample));
  }

  void count_publish(bool published) {
    if (published) {
      ++ball_published_;
    } else {
      ++ball_publish_failed_;
    }
  }

  void summarise(hal::Nanos stop_ns) {
    EmulatorSummary& sum = sum_;
    const PacerStats& ps = pacer_.stats();
    sum.run_time_s = hal::to_seconds(stop_ns - start_ns_);
    sum.periods = ps.periods;
    sum.missed_periods = ps.missed;
    sum.wake_late_mean_us = ps.periods > 0 ? static_cast<double>(ps.late_sum_ns) * 1e-3 /
                                                 static_cast<double>(ps.periods)
                                           : 0.0;
    sum.wake_late_max_us = static_cast<double>(ps.late_max_ns) * 1e-3;
    sum.commanding_active_s =
        sum.time_in_session_s[static_cast<int>(fri::Session::kCommandingActive)];
    sum.final_session = name(session_);
    if (session_ == fri::Session::kCommandingActive) sum.open_span_moved_rad = span_moved_;
    sum.final_quality = name(quality_);

    const fri::FriServerCounters& c = server_.counters();
    sum.illegal_axis_delta = c.illegal_axis_delta;
    sum.held_periods = c.held_periods;
    const fri::AxisDeltaPeaks& peaks = server_.axis_delta_peaks();
    for (std::size_t j = 0; j < 7; ++j) {
      sum.axis_delta_peak_velocity_ratio_by_joint[j] = peaks.velocity_ratio[j];
      sum.axis_delta_peak_acceleration_ratio_by_joint[j] = peaks.acceleration_ratio[j];
      if (peaks.velocity_ratio[j] > sum.axis_delta_peak_velocity_ratio) {
        sum.axis_delta_peak_velocity_ratio = peaks.velocity_ratio[j];
        sum.axis_delta_peak_velocity_joint = static_cast<int>(j) + 1;
      }
      if (peaks.acceleration_ratio[j] > sum.axis_delta_peak_acceleration_ratio) {
        sum.axis_delta_peak_acceleration_ratio = peaks.acceleration_ratio[j];
        sum.axis_delta_peak_acceleration_joint = static_cast<int>(j) + 1;
      }
    }
    auto add = [&sum](std::string key, double v) { sum.counters.emplace_back(std::move(key), v); };
    hal::append_fields(sum.counters, "fri_", c);
    const hal::LatencyHistogram& lat = server_.answer_latency();
    add("fri_answer_latency_median_us", static_cast<double>(lat.median_ns()) * 1e-3);
    add("fri_answer_latency_p99_us", static_cast<double>(lat.p99_ns()) * 1e-3);
    add("fri_answer_latency_max_us", static_cast<double>(lat.max_ns()) * 1e-3);
    hal::append_fields(sum.counters, "fault_to_client_", tap_.to_client_stats());
    for (std::size_t k = 0; k < kJunkKinds; ++k) {
      add(std::string("fault_junk_") + to_string(static_cast<JunkKind>(k)),
          static_cast<double>(tap_.junk_sent()[k]));
    }
    hal::append_fields(sum.counters, "fault_to_robot_", tap_.to_robot_stats());
    add("fault_quality_fair_periods", static_cast<double>(fair_window_periods_));
    hal::append_fields(sum.counters, "fault_ball_", ball_faults_.stats());
    add("ball_published", static_cast<double>(ball_published_));
    add("ball_publish_failed", static_cast<double>(ball_publish_failed_));
    add("ball_held_back", static_cast<double>(ball_held_back_));
    hal::append_fields(sum.counters, "camera_", world_.camera_stats());
    add("plant_hits", static_cast<double>(world_.plant().truth().hits));
    sum.plant_engine = sim::to_string(world_.plant().engine());
    static constexpr const char* kOperationModeNames[] = {"T1", "T2", "AUT"};
    sum.operation_mode = kOperationModeNames[static_cast<int>(config_.fri.operation_mode)];
    const core::Vec7 q_end = world_.plant().q();
    for (int j = 0; j < 7; ++j) {
      sum.plant_start_q_rad[static_cast<std::size_t>(j)] = config_.start_q_rad[j];
      sum.plant_final_q_rad[static_cast<std::size_t>(j)] = q_end[j];
    }
    sum.plant_final_home_error_rad = (q_end - config_.robot.q_home_rad).cwiseAbs().maxCoeff();
    add("ball_height_m", world_.plant().truth().ball_position_m.z());
  }

  const EmulatorConfig& config_;
  const EmulatorOptions& options_;
  const hal::Nanos period_ns_;
  const double period_s_;
  const hal::Nanos poll_ns_;
  const hal::Nanos end_ns_;  // < 0: until a signal
  platform::MonotonicClock clock_;
  World world_;
  fri::FriServer server_;
  FriTap tap_;
  BallFaults ball_faults_;
  std::unique_ptr<dds::DdsBallPublisher> publisher_;
  std::unique_ptr<can::CanBallPublisher> can_publisher_;
  RealTimePacer pacer_;

  EmulatorSummary sum_;
  hal::Nanos start_ns_ = 0;
  fri::Session session_{};
  fri::Quality quality_{};
  std::array<hal::BallObservation, 16> balls_{};
  bool ball_released_ = false;
  hal::Nanos release_at_ns_ = -1;
  hal::Nanos ball_low_since_ns_ = -1;
  std::uint64_t ball_published_ = 0, ball_publish_failed_ = 0, ball_held_back_ = 0;
  std::uint64_t fair_window_periods_ = 0;
  std::uint64_t stops_seen_ = 0;
  std::uint64_t can_restarts_seen_ = 0;
  fri::Joints span_start_{};  // where the open COMMANDING_ACTIVE span began
  double span_moved_ = 0.0;
};

}  // namespace

EmulatorSummary run_emulator(const EmulatorConfig& config, const EmulatorOptions& options) {
  EmulatorRun run(config, options);
  return run.run();
}

namespace {

// A time that may be "never" (stored as a negative number).
std::string seconds_or_never(double t_s) {
  if (t_s < 0.0) return "never";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", t_s);
  return buf;
}

// A counter (whole) as a whole number, any other figure with three decimals.
std::string figure(double v) {
  char buf[40];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(v));
  } else {
    std::snprintf(buf, sizeof buf, "%.3f", v);
  }
  return buf;
}

}  // namespace

std::string to_text(const EmulatorSummary& s) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "juggler-emulator summary\n"
    << "  run time              " << s.run_time_s << " s, " << s.periods << " periods, "
    << s.missed_periods << " missed; wake-up late mean " << s.wake_late_mean_us << " us, max "
    << s.wake_late_max_us << " us\n"
    << "  COMMANDING_ACTIVE     " << s.commanding_active_s << " s (first at "
    << seconds_or_never(s.first_commanding_active_s) << ")\n"
    << "  illegal axis delta    " << s.illegal_axis_delta << " safety stops; per robot period "
    << "peak velocity " << 100.0 * s.axis_delta_peak_velocity_ratio << " % (A"
    << s.axis_delta_peak_velocity_joint << "), acceleration "
    << 100.0 * s.axis_delta_peak_acceleration_ratio << " % (A"
    << s.axis_delta_peak_acceleration_joint << ") of the limits (slack " << s.axis_delta_slack
    << "); " << s.held_periods << " held periods\n"
    << "  plant joint speed     peak " << 100.0 * s.max_joint_velocity_ratio << " % of its limit (A"
    << s.max_joint_velocity_joint << "), engine " << s.plant_engine << "\n"
    << "  plant joints          moved at most " << s.plant_max_excursion_rad
    << " rad from the start; " << s.plant_final_home_error_rad << " rad from home at the end\n"
    << "  operation mode        " << s.operation_mode << "\n"
    << "  final session         " << s.final_session << ", quality " << s.final_quality << "\n"
    << "  time in quality       POOR " << s.time_in_quality_s[0] << " s, FAIR "
    << s.time_in_quality_s[1] << " s, GOOD " << s.time_in_quality_s[2] << " s, EXCELLENT "
    << s.time_in_quality_s[3] << " s\n"
    << "  ball released at      " << seconds_or_never(s.ball_released_s)
    << (s.ball_releases_s.size() > 1
            ? " (first; " + std::to_string(s.ball_releases_s.size()) + " sessions, one ball each)"
            : std::string())
    << "\n";
  for (const auto& [key, v] : s.counters) {
    if (v != 0.0) {
      o << "  " << key << std::string(key.size() < 36 ? 36 - key.size() : 1, ' ') << figure(v)
        << "\n";
    }
  }
  o << "  session changes       " << s.events.size()
    << (s.interrupted ? " (stopped by a signal)" : "") << "\n";
  return o.str();
}

std::string to_json(const EmulatorSummary& s) {
  using common::Json;
  using common::json_number;
  const auto numbers = [](const auto& values) {
    common::Json a = common::Json::array();
    for (double v : values) a.push_back(common::json_number(v));
    return a;
  };
  const auto by_name = [](const char* const* names, const double* values, int n) {
    common::Json o = common::Json::object();
    for (int i = 0; i < n; ++i) o[names[i]] = common::json_number(values[i]);
    return o;
  };
  common::Json j = common::Json::object();
  j["run_time_s"] = common::json_number(s.run_time_s);
  j["periods"] = s.periods;
  j["missed_periods"] = s.missed_periods;
  j["wake_late_mean_us"] = common::json_number(s.wake_late_mean_us);
  j["wake_late_max_us"] = common::json_number(s.wake_late_max_us);
  j["commanding_active_s"] = common::json_number(s.commanding_active_s);
  j["first_commanding_active_s"] = common::json_number(s.first_commanding_active_s);
  j["ball_released_s"] = common::json_number(s.ball_released_s);
  j["balls_released"] = s.ball_releases_s.size();
  j["plant_hits_at_last_serve"] = s.plant_hits_at_last_serve;
  j["open_span_moved_rad"] = common::json_number(s.open_span_moved_rad);
  j["illegal_axis_delta"] = s.illegal_axis_delta;
  j["axis_delta_peak_velocity_ratio"] = common::json_number(s.axis_delta_peak_velocity_ratio);
  j["axis_delta_peak_velocity_joint"] = s.axis_delta_peak_velocity_joint;
  j["axis_delta_peak_acceleration_ratio"] =
      common::json_number(s.axis_delta_peak_acceleration_ratio);
  j["axis_delta_peak_acceleration_joint"] = s.axis_delta_peak_acceleration_joint;
  j["axis_delta_slack"] = common::json_number(s.axis_delta_slack);
  j["held_periods"] = s.held_periods;
  j["max_joint_velocity_ratio"] = common::json_number(s.max_joint_velocity_ratio);
  j["max_joint_velocity_joint"] = s.max_joint_velocity_joint;
  j["plant_engine"] = s.plant_engine;
  j["operation_mode"] = s.operation_mode;
  j["plant_max_excursion_rad"] = json_number(s.plant_max_excursion_rad);
  j["plant_final_home_error_rad"] = json_number(s.plant_final_home_error_rad);
  j["plant_start_q_rad"] = numbers(s.plant_start_q_rad);
  j["plant_final_q_rad"] = numbers(s.plant_final_q_rad);
  j["final_session"] = s.final_session;
  j["final_quality"] = s.final_quality;
  j["interrupted"] = s.interrupted;
  j["hit_times_s"] = numbers(s.hit_times_s);
  j["axis_delta_peak_velocity_ratio_by_joint"] = numbers(s.axis_delta_peak_velocity_ratio_by_joint);
  j["axis_delta_peak_acceleration_ratio_by_joint"] =
      numbers(s.axis_delta_peak_acceleration_ratio_by_joint);
  common::Json stops = common::Json::array();
  for (const AxisDeltaStop& d : s.axis_delta_stops) {
    stops.push_back({{"t_s", common::json_number(d.t_s)},
                     {"position", d.position},
                     {"velocity", d.velocity},
                     {"acceleration", d.acceleration},
                     {"velocity_ratio", common::json_number(d.velocity_ratio)},
                     {"velocity_joint", d.velocity_joint},
                     {"acceleration_ratio", common::json_number(d.acceleration_ratio)},
                     {"acceleration_joint", d.acceleration_joint},
                     {"position_joint", d.position_joint}});
  }
  j["axis_delta_stops"] = std::move(stops);
  j["ball_releases_s"] = numbers(s.ball_releases_s);
  j["ball_served_s"] = numbers(s.ball_served_s);
  j["time_in_session_s"] = by_name(kSessionNames, s.time_in_session_s, 5);
  j["time_in_quality_s"] = by_name(kQualityNames, s.time_in_quality_s, 4);
  common::Json counters = common::Json::object();
  for (const auto& [key, v] : s.counters) counters[key] = common::json_number(v);
  j["counters"] = std::move(counters);
  common::Json events = common::Json::array();
  for (const SessionEvent& e : s.events) {
    events.push_back({{"t_s", common::json_number(e.t_s)},
                      {"monotonic_s", common::json_number(e.monotonic_s)},
                      {"from", e.from},
                      {"to", e.to},
                      {"quality", e.quality},
                      {"miss", common::json_number(e.miss)},
                      {"latency", common::json_number(e.latency)},
                      {"jitter", common::json_number(e.jitter)},
                      {"consecutive_misses", e.consecutive_misses},
                      {"moved_rad", common::json_number(e.moved_rad)}});
  }
  j["events"] = std::move(events);
  return j.dump(2) + "\n";
}

}  // namespace juggler::emu
