#include "emulator/emulator.hpp"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>
#include <thread>

#include "emulator/ball_faults.hpp"
#include "emulator/fri_tap.hpp"
#include "emulator/quality_fault.hpp"
#include "emulator/rt_pacer.hpp"
#include "emulator/world.hpp"
#include "realtime.hpp"
#include "juggler/can/ball_publisher.hpp"
#include "juggler/dds/ball_publisher.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/fri/send_period.hpp"
#include "juggler/fri/steady_clock.hpp"

namespace juggler::emu {

namespace {

// The arm stands at its home pose, at rest (EmulatorConfig::ball_release_home_tolerance_rad).
bool arm_ready_for_ball(const sim::Plant& plant, const EmulatorConfig& config) {
  const double tol = config.ball_release_home_tolerance_rad;
  if (tol < 0.0) return true;
  const core::Vec7 off = plant.q() - config.robot.q_home_rad;
  return off.cwiseAbs().maxCoeff() <= tol && plant.qdot().cwiseAbs().maxCoeff() <= 0.05;
}

std::atomic<bool> g_stop{false};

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
extern "C" void on_stop_signal(int) { g_stop.store(true); }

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

EmulatorSummary run_emulator(const EmulatorConfig& config, const EmulatorOptions& options) {
  const hal::Nanos period_ns = fri::send_period_ns(config.fri.send_period_s);
  fri::SteadyClock clock;
  World world(config.robot, config.world.scenario, period_ns);
  fri::FriServer server(config.fri, clock);
  FriTap tap(config.fri_to_client, config.fri_to_robot, config.seed, clock, config.fri_junk);
  if (!tap.transparent()) server.set_wire_tap(&tap);
  BallFaults ball_faults(config.ball_faults, config.seed * 31 + 7);

  std::unique_ptr<dds::DdsBallPublisher> publisher;
  std::unique_ptr<can::CanBallPublisher> can_publisher;
  if (config.ball_transport == hil::BallTransport::kCan) {
    can_publisher = std::make_unique<can::CanBallPublisher>(config.can);
    can_publisher->configure();
  } else if (config.dds_enabled) {
    publisher = std::make_unique<dds::DdsBallPublisher>(config.dds);
    publisher->configure();
  }
  server.open(to_joints(config.robot.q_home_rad));
  // The loop thread runs real-time from here (DDS's threads, created above, stay ordinary).
  std::optional<app::RealtimeScope> realtime;
  realtime.emplace(config.realtime);
  for (const std::string& warning : realtime->warnings()) {
    std::fprintf(stderr, "juggler-emulator: realtime: %s\n", warning.c_str());
  }
  if (realtime->fifo()) {  // the DDS publisher's threads, below the loop (see realtime.hpp)
    for (const std::string& p : app::make_other_threads_realtime(std::max(1, config.realtime.priority - 40))) {
      std::fprintf(stderr, "juggler-emulator: realtime: %s\n", p.c_str());
    }
  }
  std::optional<CpuWaker> waker;  // after the promotion above: the spinners stay SCHED_IDLE
  if (config.keep_cpus_awake) waker.emplace();

  g_stop.store(false);
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);

  EmulatorSummary sum;
  const double period_s = hal::to_seconds(period_ns);
  const hal::Nanos poll_ns = hal::to_nanos(config.poll_interval_s);
  const hal::Nanos end_ns = options.duration_s > 0.0 ? hal::to_nanos(options.duration_s) : -1;
  const sim::BallParams& ball = config.world.scenario.ball;
  bool ball_released = config.ball_release_after_s < 0.0;
  if (ball_released) sum.ball_released_s = 0.0;
  hal::Nanos release_at_ns = -1;

  RealTimePacer pacer(period_ns);
  const hal::Nanos start_ns = pacer.start();
  tap.attach(server, start_ns);
  fri::Session session = server.session();
  fri::Quality quality = server.quality();
  std::array<hal::BallObservation, 16> balls{};
  std::uint64_t ball_published = 0, ball_publish_failed = 0, ball_held_back = 0;
  std::uint64_t fair_window_periods = 0;
  std::uint64_t stops_seen = 0;
  sum.axis_delta_slack = config.fri.delta_slack;
  sum.axis_delta_stops.reserve(4);
  std::uint64_t can_restarts_seen = 0;
  bool failed = false;
  fri::Joints span_start{};
  double span_moved = 0.0;
  hal::Nanos ball_low_since_ns = -1;

  auto run_s = [&](hal::Nanos mono) { return hal::to_seconds(mono - start_ns); };
  for (;;) {
    const hal::Nanos deadline = pacer.next_deadline_ns();
    if (g_stop.load(std::memory_order_relaxed)) {
      sum.interrupted = true;
      break;
    }
    if (end_ns >= 0 && deadline - start_ns > end_ns) break;
    // Until the deadline: take answers as they arrive (the quality model times them) and send
    // held-back monitoring messages when due.
    for (;;) {
      (void)server.poll_answers();
      (void)tap.release();
      const hal::Nanos now = clock.now();
      if (now >= deadline) break;
      const hal::Nanos wake = std::min({deadline, tap.next_release_ns(), now + poll_ns});
      sleep_until_ns(wake);
    }
    (void)pacer.wait();
    (void)server.poll_answers();
    (void)tap.release();

    // The injected quality fault: FAIR (at most) inside its window.
    const bool fair_window = in_fair_window(config.fri_quality, deadline - start_ns);
    if (fair_window) ++fair_window_periods;
    server.set_quality_ceiling(fair_window ? fri::Quality::kFair : fri::Quality::kExcellent);

    // The robot's sample: the plant now, stamped with this deadline on CLOCK_MONOTONIC.
    fri::RobotSnapshot snapshot;
    snapshot.q = to_joints(world.plant().q());
    snapshot.tau = to_joints(world.plant().tau());
    snapshot.stamp_ns = deadline;
    if (server.send_monitor(snapshot) == hal::Status::kError) {
      // One failed send is the link's problem (counted by the server), not the emulator's.
    }
    const fri::Session now_session = server.session();
    const fri::Quality now_quality = server.quality();
    const double t = run_s(deadline);
    if (server.counters().illegal_axis_delta > stops_seen) {
      // Answers are judged as they arrive (poll_answers); the stop is reported in this period.
      stops_seen = server.counters().illegal_axis_delta;
      const fri::AxisDeltaVerdict& v = server.last_illegal_axis_delta();
      sum.axis_delta_stops.push_back({t, v.position, v.velocity, v.acceleration, v.velocity_ratio,
                                      v.velocity_joint, v.acceleration_ratio, v.acceleration_joint,
                                      v.position_joint});
      if (!options.quiet) {
        std::fprintf(stderr,
                     "juggler-emulator: t %8.3f s  illegal axis delta (%s%s%s): velocity %.3f of "
                     "the limit (A%d), acceleration %.3f (A%d)%s\n",
                     t, v.position ? "position " : "", v.velocity ? "velocity " : "",
                     v.acceleration ? "acceleration" : "", v.velocity_ratio, v.velocity_joint,
                     v.acceleration_ratio, v.acceleration_joint,
                     v.position ? (std::string(", A") + std::to_string(v.position_joint) +
                                   " beyond its position limit").c_str()
                                : "");
      }
    }
    if (session == fri::Session::kCommandingActive) {
      for (int j = 0; j < 7; ++j) {
        const auto k = static_cast<std::size_t>(j);
        span_moved = std::max(span_moved, std::abs(server.commanded_position()[k] - span_start[k]));
      }
    }
    if (now_session != session) {
      const fri::FriServer::LinkStats& ls = server.link_stats();
      sum.events.push_back({t, hal::to_seconds(deadline), name(session), name(now_session),
                            name(now_quality), ls.miss, ls.latency, ls.jitter,
                            ls.consecutive_misses,
                            session == fri::Session::kCommandingActive ? span_moved : 0.0});
      if (now_session == fri::Session::kCommandingActive) {
        span_start = server.commanded_position();
        span_moved = 0.0;
      }
      if (!options.quiet) {
        std::fprintf(stderr,
                     "juggler-emulator: t %8.3f s  %s -> %s (quality %s: miss %.2f, latency "
                     "%.2f, jitter %.2f of the period, %d consecutive misses)\n",
                     t, name(session), name(now_session), name(now_quality), ls.miss, ls.latency,
                     ls.jitter, ls.consecutive_misses);
      }
      if (now_session == fri::Session::kCommandingActive) {
        if (sum.first_commanding_active_s < 0.0) sum.first_commanding_active_s = t;
        // One ball per session: each COMMANDING_ACTIVE entry takes the ball out of play (unseen)
        // and releases it at its start after the delay, wherever the last session left it.
        if (config.ball_release_after_s >= 0.0) {
          ball_released = false;
          release_at_ns = deadline + hal::to_nanos(config.ball_release_after_s);
          ball_low_since_ns = -1;
        }
      }
      session = now_session;
    }
    quality = now_quality;
    sum.time_in_session_s[static_cast<int>(session)] += period_s;
    sum.time_in_quality_s[static_cast<int>(quality)] += period_s;

    // The plant follows the interpolator (the client's command while commanding, else held).
    try {
      // Until it is released the ball falls unseen beside the paddle; at the release it is put
      // back at its start (one integrator restart).
      if (!ball_released && release_at_ns >= 0 && deadline >= release_at_ns &&
          arm_ready_for_ball(world.plant(), config)) {
        ball_released = true;
        if (sum.ball_released_s < 0.0) sum.ball_released_s = t;
        sum.ball_releases_s.push_back(t);
        world.place_ball(ball.start_position_m, ball.start_velocity_mps);
        if (!options.quiet) std::fprintf(stderr, "juggler-emulator: t %8.3f s  ball released\n", t);
      }
      // A ball lying low for long enough is thrown in again.
      if (ball_released && config.reserve_ball_after_s > 0.0) {
        if (world.plant().truth().ball_position_m.z() >= config.reserve_below_m) {
          ball_low_since_ns = -1;
        } else if (ball_low_since_ns < 0) {
          ball_low_since_ns = deadline;
        } else if (deadline - ball_low_since_ns >= hal::to_nanos(config.reserve_ball_after_s)) {
          world.place_ball(ball.start_position_m, ball.start_velocity_mps);
          ball_low_since_ns = -1;
          sum.ball_served_s.push_back(t);
          sum.plant_hits_at_last_serve = world.plant().truth().hits;
          if (!options.quiet) std::fprintf(stderr, "juggler-emulator: t %8.3f s  ball served again\n", t);
        }
      }
      const std::uint64_t hits_before = world.plant().truth().hits;
      world.step(to_vec(server.commanded_position()));
      if (world.plant().truth().hits > hits_before) sum.hit_times_s.push_back(t);
      const core::Vec7& qdot = world.plant().qdot();
      for (int j = 0; j < 7; ++j) {
        const double ratio =
            std::abs(qdot[j]) / config.robot.joints[static_cast<std::size_t>(j)].qd_max_rad_s;
        if (ratio > sum.max_joint_velocity_ratio) {
          sum.max_joint_velocity_ratio = ratio;
          sum.max_joint_velocity_joint = j + 1;
        }
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler-emulator: the plant failed: %s\n", e.what());
      failed = true;
      break;
    }

    // The tracker: camera samples due now, through the ball faults, onto CLOCK_MONOTONIC (plant
    // time p corresponds to start + period + p + the missed periods so far).
    const hal::Nanos plant_to_mono = start_ns + period_ns +
                                     static_cast<hal::Nanos>(pacer.stats().missed) * period_ns;
    const int n = world.poll_ball(balls);
    for (int i = 0; i < n; ++i) {
      hal::BallObservation obs = balls[static_cast<std::size_t>(i)];
      if (!ball_released) {
        ++ball_held_back;
        continue;
      }
      if (!ball_faults.apply(obs)) continue;
      if (can_publisher) {
        // A CAN tracker shares no clock with the juggler: it sends the sample's age at send.
        if (ball_faults.stats().restarts > can_restarts_seen) {
          can_restarts_seen = ball_faults.stats().restarts;
          can_publisher->set_next_counter(0);
        }
        can::TrackerSample sample;
        for (int k = 0; k < 3; ++k) sample.position_m[k] = obs.position_m[static_cast<std::size_t>(k)];
        sample.age_ns =
            clock.now() - (obs.capture_stamp_ns + ball_faults.tracker_clock_offset_ns() + plant_to_mono);
        sample.sigma_m = static_cast<double>(obs.sigma_m);
        sample.quality_pct = 100;
        if (can_publisher->publish(sample)) {
          ++ball_published;
        } else {
          ++ball_publish_failed;
        }
        continue;
      }
      if (!publisher) continue;
      dds::RawBallSample sample{};
      sample.capture_ns = obs.capture_stamp_ns + plant_to_mono;
      sample.seq = obs.seq;
      for (int k = 0; k < 3; ++k) sample.position_m[k] = obs.position_m[static_cast<std::size_t>(k)];
      sample.sigma_m = obs.sigma_m;
      if (publisher->publish(sample)) {
        ++ball_published;
      } else {
        ++ball_publish_failed;
      }
    }
  }
  const hal::Nanos stop_ns = clock.now();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  waker.reset();
  realtime.reset();
  server.close();
  if (publisher) publisher->shutdown();
  if (can_publisher) can_publisher->shutdown();

  const PacerStats& ps = pacer.stats();
  sum.run_time_s = hal::to_seconds(stop_ns - start_ns);
  sum.periods = ps.periods;
  sum.missed_periods = ps.missed;
  sum.wake_late_mean_us = ps.periods > 0 ? static_cast<double>(ps.late_sum_ns) * 1e-3 / static_cast<double>(ps.periods) : 0.0;
  sum.wake_late_max_us = static_cast<double>(ps.late_max_ns) * 1e-3;
  sum.commanding_active_s = sum.time_in_session_s[static_cast<int>(fri::Session::kCommandingActive)];
  sum.final_session = name(session);
  if (session == fri::Session::kCommandingActive) sum.open_span_moved_rad = span_moved;
  sum.final_quality = name(quality);

  const fri::FriServerCounters& c = server.counters();
  sum.illegal_axis_delta = c.illegal_axis_delta;
  sum.held_periods = c.held_periods;
  const fri::AxisDeltaPeaks& peaks = server.axis_delta_peaks();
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
  add("fri_sent", static_cast<double>(c.sent));
  add("fri_answers", static_cast<double>(c.answers));
  add("fri_answers_on_time", static_cast<double>(c.on_time));
  add("fri_answers_late", static_cast<double>(c.late));
  add("fri_answers_missing", static_cast<double>(c.missing));
  add("fri_answers_duplicate", static_cast<double>(c.duplicate));
  add("fri_answers_unknown_seq", static_cast<double>(c.unknown_seq));
  add("fri_inconsistent_wait", static_cast<double>(c.inconsistent_wait));
  add("fri_no_position", static_cast<double>(c.no_position));
  add("fri_illegal_axis_delta", static_cast<double>(c.illegal_axis_delta));
  add("fri_illegal_axis_delta_position", static_cast<double>(c.illegal_axis_delta_position));
  add("fri_illegal_axis_delta_velocity", static_cast<double>(c.illegal_axis_delta_velocity));
  add("fri_illegal_axis_delta_acceleration", static_cast<double>(c.illegal_axis_delta_acceleration));
  add("fri_axis_delta_judged", static_cast<double>(c.axis_delta_judged));
  add("fri_held_periods", static_cast<double>(c.held_periods));
  add("fri_commanding_entered", static_cast<double>(c.commanding_entered));
  add("fri_commanding_left", static_cast<double>(c.commanding_left));
  add("fri_left_on_timeout", static_cast<double>(c.left_on_timeout));
  add("fri_left_on_quality", static_cast<double>(c.left_on_quality));
  add("fri_send_errors", static_cast<double>(c.send_errors));
  for (std::size_t r = 1; r < fri::kRejectCount; ++r) {
    add(std::string("fri_rejected_") + fri::to_string(static_cast<fri::Reject>(r)),
        static_cast<double>(c.rejected.by_reason[r]));
  }
  const hal::LatencyHistogram& lat = server.answer_latency();
  add("fri_answer_latency_median_us", static_cast<double>(lat.median_ns()) * 1e-3);
  add("fri_answer_latency_p99_us", static_cast<double>(lat.p99_ns()) * 1e-3);
  add("fri_answer_latency_max_us", static_cast<double>(lat.max_ns()) * 1e-3);
  auto add_link = [&add](const std::string& p, const LinkFaultStats& s) {
    add(p + "dropped_random", static_cast<double>(s.dropped_random));
    add(p + "dropped_burst", static_cast<double>(s.dropped_burst));
    add(p + "bursts", static_cast<double>(s.bursts));
    add(p + "dropped_outage", static_cast<double>(s.dropped_outage));
    add(p + "dropped_overflow", static_cast<double>(s.dropped_overflow));
    add(p + "duplicated", static_cast<double>(s.duplicated));
    add(p + "reordered", static_cast<double>(s.reordered));
    add(p + "corrupted", static_cast<double>(s.corrupted));
    add(p + "delayed", static_cast<double>(s.delayed));
  };
  add_link("fault_to_client_", tap.to_client_stats());
  for (std::size_t k = 0; k < kJunkKinds; ++k) {
    add(std::string("fault_junk_") + to_string(static_cast<JunkKind>(k)),
        static_cast<double>(tap.junk_sent()[k]));
  }
  add_link("fault_to_robot_", tap.to_robot_stats());
  add("fault_quality_fair_periods", static_cast<double>(fair_window_periods));
  const BallFaultStats& bf = ball_faults.stats();
  add("fault_ball_suppressed_outage", static_cast<double>(bf.suppressed_outage));
  add("fault_ball_stuck", static_cast<double>(bf.stuck));
  add("fault_ball_outliers", static_cast<double>(bf.outliers));
  add("fault_ball_backwards", static_cast<double>(bf.backwards));
  add("fault_ball_restarts", static_cast<double>(bf.restarts));
  add("ball_published", static_cast<double>(ball_published));
  add("ball_publish_failed", static_cast<double>(ball_publish_failed));
  add("ball_held_back", static_cast<double>(ball_held_back));
  add("camera_captures", static_cast<double>(world.camera_stats().captures));
  add("camera_dropouts", static_cast<double>(world.camera_stats().dropped));
  add("plant_hits", static_cast<double>(world.plant().truth().hits));
  sum.plant_engine = sim::to_string(world.plant().engine());
  add("ball_height_m", world.plant().truth().ball_position_m.z());
  if (failed) throw std::runtime_error("the plant failed (see above)");
  return sum;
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
    << "  plant joint speed     peak " << 100.0 * s.max_joint_velocity_ratio
    << " % of its limit (A" << s.max_joint_velocity_joint << "), engine " << s.plant_engine
    << "\n"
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
      o << "  " << key << std::string(key.size() < 36 ? 36 - key.size() : 1, ' ') << figure(v) << "\n";
    }
  }
  o << "  session changes       " << s.events.size() << (s.interrupted ? " (stopped by a signal)" : "") << "\n";
  return o.str();
}

std::string to_json(const EmulatorSummary& s) {
  std::ostringstream o;
  o.precision(9);
  o << "{\n  \"run_time_s\": " << s.run_time_s << ",\n  \"periods\": " << s.periods
    << ",\n  \"missed_periods\": " << s.missed_periods
    << ",\n  \"wake_late_mean_us\": " << s.wake_late_mean_us
    << ",\n  \"wake_late_max_us\": " << s.wake_late_max_us
    << ",\n  \"commanding_active_s\": " << s.commanding_active_s
    << ",\n  \"first_commanding_active_s\": " << s.first_commanding_active_s
    << ",\n  \"ball_released_s\": " << s.ball_released_s
    << ",\n  \"balls_released\": " << s.ball_releases_s.size()
    << ",\n  \"plant_hits_at_last_serve\": " << s.plant_hits_at_last_serve
    << ",\n  \"open_span_moved_rad\": " << s.open_span_moved_rad
    << ",\n  \"illegal_axis_delta\": " << s.illegal_axis_delta
    << ",\n  \"axis_delta_peak_velocity_ratio\": " << s.axis_delta_peak_velocity_ratio
    << ",\n  \"axis_delta_peak_velocity_joint\": " << s.axis_delta_peak_velocity_joint
    << ",\n  \"axis_delta_peak_acceleration_ratio\": " << s.axis_delta_peak_acceleration_ratio
    << ",\n  \"axis_delta_peak_acceleration_joint\": " << s.axis_delta_peak_acceleration_joint
    << ",\n  \"axis_delta_slack\": " << s.axis_delta_slack
    << ",\n  \"held_periods\": " << s.held_periods
    << ",\n  \"max_joint_velocity_ratio\": " << s.max_joint_velocity_ratio
    << ",\n  \"max_joint_velocity_joint\": " << s.max_joint_velocity_joint
    << ",\n  \"plant_engine\": \"" << s.plant_engine << "\""
    << ",\n  \"final_session\": \"" << s.final_session << "\",\n  \"final_quality\": \""
    << s.final_quality << "\",\n  \"interrupted\": " << (s.interrupted ? "true" : "false")
    << ",\n  \"hit_times_s\": [";
  for (std::size_t i = 0; i < s.hit_times_s.size(); ++i) o << (i ? ", " : "") << s.hit_times_s[i];
  o << "],\n  \"axis_delta_peak_velocity_ratio_by_joint\": [";
  for (std::size_t i = 0; i < 7; ++i) o << (i ? ", " : "") << s.axis_delta_peak_velocity_ratio_by_joint[i];
  o << "],\n  \"axis_delta_peak_acceleration_ratio_by_joint\": [";
  for (std::size_t i = 0; i < 7; ++i) o << (i ? ", " : "") << s.axis_delta_peak_acceleration_ratio_by_joint[i];
  o << "],\n  \"axis_delta_stops\": [";
  for (std::size_t i = 0; i < s.axis_delta_stops.size(); ++i) {
    const AxisDeltaStop& d = s.axis_delta_stops[i];
    auto flag = [](bool b) { return b ? "true" : "false"; };
    o << (i ? "," : "") << "\n    {\"t_s\": " << d.t_s << ", \"position\": " << flag(d.position)
      << ", \"velocity\": " << flag(d.velocity) << ", \"acceleration\": " << flag(d.acceleration)
      << ", \"velocity_ratio\": " << d.velocity_ratio << ", \"velocity_joint\": " << d.velocity_joint
      << ", \"acceleration_ratio\": " << d.acceleration_ratio
      << ", \"acceleration_joint\": " << d.acceleration_joint
      << ", \"position_joint\": " << d.position_joint << "}";
  }
  o << (s.axis_delta_stops.empty() ? "" : "\n  ") << "],\n  \"ball_releases_s\": [";
  for (std::size_t i = 0; i < s.ball_releases_s.size(); ++i) o << (i ? ", " : "") << s.ball_releases_s[i];
  o << "],\n  \"ball_served_s\": [";
  for (std::size_t i = 0; i < s.ball_served_s.size(); ++i) o << (i ? ", " : "") << s.ball_served_s[i];
  o << "],\n  \"time_in_session_s\": {";
  for (int i = 0; i < 5; ++i) o << (i ? ", " : "") << "\"" << kSessionNames[i] << "\": " << s.time_in_session_s[i];
  o << "},\n  \"time_in_quality_s\": {";
  for (int i = 0; i < 4; ++i) o << (i ? ", " : "") << "\"" << kQualityNames[i] << "\": " << s.time_in_quality_s[i];
  o << "},\n  \"counters\": {";
  for (std::size_t i = 0; i < s.counters.size(); ++i) {
    o << (i ? ", " : "") << "\n    \"" << s.counters[i].first << "\": " << s.counters[i].second;
  }
  o << "\n  },\n  \"events\": [";
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const SessionEvent& e = s.events[i];
    o << (i ? "," : "") << "\n    {\"t_s\": " << e.t_s << ", \"monotonic_s\": " << e.monotonic_s
      << ", \"from\": \"" << e.from << "\", \"to\": \"" << e.to << "\", \"quality\": \"" << e.quality
      << "\", \"miss\": " << e.miss << ", \"latency\": " << e.latency
      << ", \"jitter\": " << e.jitter << ", \"consecutive_misses\": " << e.consecutive_misses
      << ", \"moved_rad\": " << e.moved_rad << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

}  // namespace juggler::emu
