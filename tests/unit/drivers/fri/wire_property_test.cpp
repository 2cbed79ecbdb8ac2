// The command-limits property extended to the wire: the executive drives a real FriClient over
// real UDP on loopback, against a robot in this test that plays the conservative model exactly
// (facts.md section 6): it applies only the answer to its newest message, and only if that
// answer came before its next message; otherwise it holds. Random lost, late and duplicated
// messages, stalls of the client, quality FAIR, safety stops, session drops, random law gains,
// starts near every limit. Every period the robot applied an answer is judged against the robot's
// own positions of its two previous periods (a held period is zero velocity), with the core's
// limits (0.95 v_max, 1.0 a_max, the band minus the position margin): 0 violations.
//
// Lock-step, not real time: the HAL clock is the steady clock plus a jump of one period per robot
// period, so the robot's stamps and the client's clock agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "juggler/core/executive.hpp"
#include "juggler/fri/codec.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/udp.hpp"
#include "scripted_controller.hpp"  // JumpClock
#include "shipped_model.hpp"

namespace juggler::fri {
namespace {

using core::RobotModel;
using core::Vec7;

/// A ball bouncing off a plane at the paddle's height near the axis, seen every 5 ms, on the HAL
/// clock: enough for the executive to juggle at it (random gains make the arm work hard).
class BouncingBall final : public hal::BallSource {
 public:
  BouncingBall(const hal::Clock& clock, double x, double y, double z, double floor_z)
      : clock_(clock), t0_(clock.now()), p_{x, y, z}, floor_(floor_z) {}
  int poll(std::span<hal::BallObservation> out) noexcept override {
    const double t = hal::to_seconds(clock_.now() - t0_);
    while (t_ + 1e-4 <= t) {
      v_z_ -= 9.81 * 1e-4;
      p_[2] += v_z_ * 1e-4;
      if (p_[2] < floor_ && v_z_ < 0) v_z_ = -0.95 * v_z_;
      t_ += 1e-4;
    }
    if (out.empty() || t < next_) return 0;
    next_ += 0.005;
    out[0].capture_stamp_ns = clock_.now();
    out[0].seq = ++seq_;
    out[0].position_m = hal::Vec3::from(Eigen::Vector3d(p_[0], p_[1], p_[2]));
    out[0].sigma_m = 0.0015f;
    return 1;
  }

 private:
  const hal::Clock& clock_;
  hal::Nanos t0_;
  double p_[3];
  double floor_;
  double v_z_ = 0.0, t_ = 0.0, next_ = 0.0;
  std::uint32_t seq_ = 0;
};

/// The judge: per robot period, the robot's own positions.
struct Judge {
  Judge(const RobotModel& m, const core::IkParams& ik, double T) : T_(T) {
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = m.joints[static_cast<std::size_t>(i)];
      lo_[i] = j.q_min_rad + ik.position_margin_rad;
      hi_[i] = j.q_max_rad - ik.position_margin_rad;
      v_[i] = j.qd_max_rad_s * ik.velocity_scale;
      a_[i] = j.qdd_max_rad_s2 * ik.acceleration_scale;
    }
  }
  void start(const Vec7& q) { p1_ = p2_ = q; }
  void hold() { p2_ = p1_; }
  /// The robot applied `q` this period: the broken inequalities (0 when all hold).
  int applied(const Vec7& q) {
    int broken = 0;
    for (int i = 0; i < core::kJoints; ++i) {
      const double out_now = std::max(q[i] - hi_[i], lo_[i] - q[i]);
      const double out_before = std::max(p1_[i] - hi_[i], lo_[i] - p1_[i]);
      if (!std::isfinite(q[i])) ++broken;
      if (out_now > 1e-9 && out_now > out_before + 1e-9) ++broken;
      if (std::abs(q[i] - p1_[i]) / T_ > v_[i] * (1 + 1e-9) + 1e-9) ++broken;
      const double a = std::abs(q[i] - 2 * p1_[i] + p2_[i]) / (T_ * T_);
      peak_accel_ratio = std::max(peak_accel_ratio, a / a_[i]);
      if (a > a_[i] * (1 + 1e-9) + 1e-6) ++broken;
    }
    p2_ = p1_;
    p1_ = q;
    return broken;
  }
  double peak_accel_ratio = 0.0;

 private:
  double T_;
  Vec7 lo_, hi_, v_, a_, p1_, p2_;
};

hal::Nanos stamp_of(std::uint32_t seq, double T) { return hal::to_nanos(1.0 + seq * T); }

TEST(FriWire, ExecutiveAndClientKeepEveryRobotPeriodInsideTheLimitsOverHundredThousandCycles) {
  const RobotModel m = juggler::testing::shipped_model("iiwa7");
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const std::uint32_t period_ms : {1u, 2u, 5u, 10u}) {
    SCOPED_TRACE(period_ms);
    const double T = period_ms * 1e-3;
    std::uint64_t cycles = 0, applied = 0, held = 0, violations = 0, lost = 0, late = 0, dup = 0,
                  stalls = 0, episodes = 0;
    std::uint64_t wire_braked = 0, rebased = 0;
    double peak = 0.0;
    while (cycles < 100'000) {
      ++episodes;
      testing::JumpClock clock;
      core::ExecutiveParams params;
      if (u(rng) < 0.3) params.law.Kp = params.law.Kv = 50.0 * u(rng);
      if (u(rng) < 0.1) params.law.l = 1e6;  // absurd task speeds
      params.supervisor.homing_speed_scale = 0.25 + 0.7 * u(rng);
      // Starts at rest near and beyond every margin, or away from home.
      Vec7 start;
      for (int i = 0; i < core::kJoints; ++i) {
        const core::Joint& j = m.joints[static_cast<std::size_t>(i)];
        const double r = u(rng);
        if (r < 0.1)
          start[i] = j.q_max_rad - params.ik.position_margin_rad + (u(rng) - 0.3) * 0.02;
        else if (r < 0.2)
          start[i] = j.q_min_rad + params.ik.position_margin_rad + (u(rng) - 0.7) * 0.02;
        else
          start[i] = m.q_home_rad[i] + (u(rng) - 0.5) * (r < 0.6 ? 0.02 : 1.0);
        start[i] = std::clamp(start[i], j.q_min_rad, j.q_max_rad);
      }

      UdpSocket robot;
      robot.open(make_endpoint("127.0.0.1", 0));
      FriClientParams cp;
      cp.local_address = "127.0.0.1";
      cp.local_port = 0;
      cp.controller_address = "127.0.0.1";
      cp.controller_port = robot.local().port;
      cp.send_period_s = T;
      cp.check_arrival_period = false;  // lock-step: not paced in real time
      cp.connect_timeout_s = 0.0;       // the robot sends only after activate()
      cp.clamp_margin_rad = params.ik.position_margin_rad * u(rng);
      for (std::size_t i = 0; i < 7; ++i) {
        cp.q_min_rad[i] = m.joints[i].q_min_rad;
        cp.q_max_rad[i] = m.joints[i].q_max_rad;
        cp.qd_max_rad_s[i] = m.joints[i].qd_max_rad_s;
        cp.qdd_max_rad_s2[i] = m.joints[i].qdd_max_rad_s2;
      }
      cp.velocity_scale = params.ik.velocity_scale;
      cp.acceleration_scale = params.ik.acceleration_scale;
      FriClient client(cp, clock);
      client.configure();
      client.activate();
      const Endpoint to_client = client.local_endpoint();
      BouncingBall ball(clock, 0.88 + 0.1 * (u(rng) - 0.5), 0.1 * (u(rng) - 0.5), 1.0, 0.25);
      core::Executive exec(m, params, client, ball, clock, nullptr);
      exec.activate();

      Judge judge(m, params.ik, T);
      Vec7 p = start;  // the robot's interpolator position this period
      judge.start(p);
      Session session = Session::kCommandingWait;
      int wait_ok = 0;
      Quality quality = Quality::kExcellent;
      Safety safety = Safety::kNormal;
      int down = 0;   // periods left out of commanding (a session drop)
      int stall = 0;  // periods the client does not run (its process stalled)
      std::uint32_t seq = 0;
      const int length = 2000 + static_cast<int>(u(rng) * 6000);
      std::array<std::uint8_t, kMaxDatagramBytes + 1> buf{};
      for (int k = 0; k < length && exec.mode() != core::Mode::kStop; ++k, ++cycles) {
        ++seq;
        const double r = u(rng);
        if (session == Session::kCommandingActive) {
          if (r < 0.0002)
            quality = Quality::kFair;
          else if (r < 0.0004)
            safety = Safety::kStopLevel1;
          else if (r < 0.0006)
            down = 5 + static_cast<int>(u(rng) * 50);
        }
        if (u(rng) < 0.003) stall = 1 + static_cast<int>(u(rng) * (u(rng) < 0.5 ? 3 : 60));
        const bool lose = u(rng) < 0.02;
        const bool duplicate = u(rng) < 0.01;
        const bool drop_answer = u(rng) < 0.02;  // it arrives after the next message: dropped
        if (down > 0 && --down == 0) session = Session::kCommandingWait, wait_ok = 0;
        const Session sent_session = down > 0 ? Session::kMonitoringReady : session;

        MonitorMsg msg = testing::make_monitor(seq, sent_session, quality);
        msg.send_period_ms = period_ms;
        msg.safety = safety;
        msg.ipo_q = msg.q_commanded = msg.q_measured = [&] {
          Joints j{};
          for (std::size_t i = 0; i < 7; ++i) j[i] = p[static_cast<int>(i)];
          return j;
        }();
        const hal::Nanos t = stamp_of(seq, T);
        msg.stamp_sec = static_cast<std::uint32_t>(t / hal::kNanosPerSecond);
        msg.stamp_nanosec = static_cast<std::uint32_t>(t % hal::kNanosPerSecond);
        if (!lose) {
          std::array<std::uint8_t, kMaxDatagramBytes> out{};
          const EncodeResult e = encode_monitor(msg, out);
          ASSERT_EQ(e.status, EncodeStatus::kOk);
          for (int copies = duplicate ? 2 : 1; copies > 0; --copies) {
            ASSERT_EQ(robot.send_to(std::span<const std::uint8_t>(out.data(), e.size), to_client),
                      UdpSocket::Io::kOk);
          }
        }
        lost += lose;
        dup += duplicate;
        if (stall > 0) {
          --stall;
          ++stalls;
        } else if (!lose) {
          (void)exec.cycle();
        }
        // The robot takes the answers that arrived this period: only one reflecting the message it
        // sent last, and only if it came in time.
        bool applied_now = false;
        Joints answer{};
        for (;;) {
          std::size_t size = 0;
          Endpoint from{};
          bool truncated = false;
          hal::Nanos age = 0;
          if (robot.receive(buf, size, from, truncated, age) != UdpSocket::Io::kOk) break;
          CommandMsg c;
          ASSERT_EQ(decode_command(std::span<const std::uint8_t>(buf.data(), size), c),
                    Reject::kNone);
          if (c.reflected_seq == seq && c.has_joint_position) {
            applied_now = true;
            answer = c.q;
          }
        }
        if (drop_answer && applied_now) {
          applied_now = false;
          ++late;
        }
        if (sent_session == Session::kCommandingWait && applied_now) {
          bool consistent = true;
          for (std::size_t i = 0; i < 7; ++i)
            consistent &= std::abs(answer[i] - p[static_cast<int>(i)]) < 1e-6;
          wait_ok = consistent ? wait_ok + 1 : 0;
          if (wait_ok >= 20) session = Session::kCommandingActive;
          applied_now = false;  // nothing moves in COMMANDING_WAIT
        }
        if (sent_session == Session::kCommandingActive && applied_now) {
          Vec7 q;
          for (int i = 0; i < 7; ++i) q[i] = answer[static_cast<std::size_t>(i)];
          const int broken = judge.applied(q);
          violations += static_cast<std::uint64_t>(broken);
          ASSERT_EQ(broken, 0) << "period " << k << " episode " << episodes;
          p = q;
          ++applied;
        } else {
          judge.hold();
          ++held;
        }
        clock.jump(T);
      }
      wire_braked += client.wire_counters().braked;
      rebased += exec.periods_rebased();
      peak = std::max(peak, judge.peak_accel_ratio);
      EXPECT_EQ(client.wire_counters().violations, 0u) << "episode " << episodes;
      EXPECT_EQ(exec.limit_violations(), 0u) << "episode " << episodes;
    }
    EXPECT_EQ(violations, 0u);
    // The paths were really taken.
    EXPECT_GT(applied, 50'000u);
    EXPECT_GT(lost, 1000u);
    EXPECT_GT(late, 1000u);
    EXPECT_GT(stalls, 1000u);
    EXPECT_GT(wire_braked, 100u);
    EXPECT_GT(rebased, 1000u);
    std::printf(
        "T %u ms: %llu cycles in %llu episodes, %llu applied, %llu held (%llu lost, %llu late, "
        "%llu stalled, %llu duplicated), %llu braking steps by the client, %llu re-based, "
        "peak acceleration %.3f of a_max\n",
        period_ms, static_cast<unsigned long long>(cycles),
        static_cast<unsigned long long>(episodes), static_cast<unsigned long long>(applied),
        static_cast<unsigned long long>(held), static_cast<unsigned long long>(lost),
        static_cast<unsigned long long>(late), static_cast<unsigned long long>(stalls),
        static_cast<unsigned long long>(dup), static_cast<unsigned long long>(wire_braked),
        static_cast<unsigned long long>(rebased), peak);
  }
}

}  // namespace
}  // namespace juggler::fri
