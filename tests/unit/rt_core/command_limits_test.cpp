// Every command the arm receives is inside its limits, on every path: the discrete-time limiter,
// the independent command-stream monitor, and the executive's fallbacks, checked on the stream of
// commands actually sent with a third, separate piece of arithmetic (StreamCheck below).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "fake_hal.hpp"  // tests/support
#include "juggler/core/executive.hpp"
#include "juggler/core/ik.hpp"
#include "juggler/core/monitor.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPeriods_s[] = {0.001, 0.002, 0.005, 0.010};

RobotModel iiwa7() { return testing::shipped_model("iiwa7"); }

// The three inequalities of the issue, on positions only:
//   q inside the band (or, while outside it, no further out than before),
//   |q[k] - q[k-1]| / T <= v_max,  |q[k] - 2 q[k-1] + q[k-2]| / T^2 <= a_max.
// The history starts at rest at the robot's position.
class StreamCheck {
 public:
  StreamCheck(const RobotModel& m, const IkParams& p, double T) : T_(T) {
    for (int i = 0; i < kJoints; ++i) {
      const Joint& j = m.joints[static_cast<std::size_t>(i)];
      lo_[i] = j.q_min_rad + p.position_margin_rad;
      hi_[i] = j.q_max_rad - p.position_margin_rad;
      v_[i] = j.qd_max_rad_s * p.velocity_scale;
      a_[i] = j.qdd_max_rad_s2 * p.acceleration_scale;
    }
  }
  void start(const Vec7& q_robot) {
    q1_ = q_robot;
    q2_ = q_robot;
  }
  // Returns the number of inequalities broken by `q` (0 when all hold) and advances.
  int add(const Vec7& q) {
    int broken = 0;
    for (int i = 0; i < kJoints; ++i) {
      if (!std::isfinite(q[i])) {
        ++broken;
        continue;
      }
      const double out_now = std::max(q[i] - hi_[i], lo_[i] - q[i]);
      const double out_before = std::max(q1_[i] - hi_[i], lo_[i] - q1_[i]);
      if (out_now > 1e-9 && out_now > out_before + 1e-9) ++broken;
      if (std::abs(q[i] - q1_[i]) / T_ > v_[i] * (1 + 1e-9) + 1e-9) ++broken;
      if (std::abs(q[i] - 2 * q1_[i] + q2_[i]) / (T_ * T_) > a_[i] * (1 + 1e-9) + 1e-6) ++broken;
    }
    max_accel_ratio_ = std::max(max_accel_ratio_, accel_ratio(q));
    q2_ = q1_;
    q1_ = q;
    return broken;
  }
  /// A robot period in which the robot held (it applied no command): its position repeats, zero
  /// velocity; the robot's own stop is not judged.
  void hold() { q2_ = q1_; }
  [[nodiscard]] double max_accel_ratio() const { return max_accel_ratio_; }

 private:
  double accel_ratio(const Vec7& q) const {
    double r = 0.0;
    for (int i = 0; i < kJoints; ++i) {
      r = std::max(r, std::abs(q[i] - 2 * q1_[i] + q2_[i]) / (T_ * T_) / a_[i]);
    }
    return r;
  }
  double T_;
  Vec7 lo_, hi_, v_, a_;
  Vec7 q1_ = Vec7::Zero(), q2_ = Vec7::Zero();
  double max_accel_ratio_ = 0.0;
};

// ---------------------------------------------------------------------------------------------
// The limiter alone.

TEST(JointLimiter, BrakingSpeedIsTheExactDiscreteStoppingBound) {
  // From v = braking_speed(room), braking by a T per step covers at most `room`, and a hair more
  // speed would not fit: the bound is tight.
  for (const double T : kPeriods_s) {
    for (const double room : {0.0, 1e-7, 1e-4, 0.003, 0.05, 0.4, 2.0}) {
      const double a = 10.0;
      const double v = JointLimiter::braking_speed(room, a, T);
      auto travel = [&](double v0) {
        double x = 0.0, vel = v0;
        while (vel > 0.0) {
          x += vel * T;
          vel = std::max(vel - a * T, 0.0);
        }
        return x;
      };
      EXPECT_LE(travel(v), room + 1e-12) << "T " << T << " room " << room;
      if (room > 0.0) {
        EXPECT_GT(travel(v * 1.001 + 1e-9), room) << "T " << T << " room " << room;
      }
    }
  }
}

TEST(JointLimiter, A2DrivenIntoItsLimitKeepsEveryInequalityAtEachPeriod) {
  // The review's case: the continuous-time bound peaked at 1.55 x qdd_max (1 ms) and 2 x (4 ms).
  const RobotModel m = iiwa7();
  const IkParams p;
  const JointLimiter lim(m, p);
  for (const double T : {0.001, 0.002, 0.004, 0.005, 0.010}) {
    StreamCheck check(m, p, T);
    Vec7 q = m.q_home_rad, qd = Vec7::Zero();
    check.start(q);
    Vec7 qd_des = Vec7::Zero();
    qd_des[1] = 10.0;
    double peak = q[1];
    for (int k = 0; k < static_cast<int>(5.0 / T); ++k) {
      const LimitedCommand out = lim.apply(q, qd, qd_des, T);
      ASSERT_EQ(check.add(out.q_rad), 0) << "T " << T << " cycle " << k;
      EXPECT_EQ(out.flags & kLimitOverrun, 0);
      q = out.q_rad;
      qd = out.qd_rad_s;
      peak = std::max(peak, q[1]);
    }
    EXPECT_LE(check.max_accel_ratio(), 1.0 + 1e-9) << "T " << T;
    EXPECT_LE(peak, m.joints[1].q_max_rad - p.position_margin_rad + 1e-9);
    EXPECT_GT(peak, m.joints[1].q_max_rad - p.position_margin_rad - 2e-3);  // it does get there
    EXPECT_NEAR(qd[1], 0.0, 1e-9);
  }
}

TEST(JointLimiter, VelocityOutsideTheBrakingBoxBrakesAtTheLimitAndFlagsTheOverrun) {
  // The review's second case: a previous velocity the band can no longer absorb. The acceleration
  // limit holds, the margin is what gives, and the overrun is flagged (a fault in the executive).
  const RobotModel m = iiwa7();
  const IkParams p;
  const JointLimiter lim(m, p);
  const double T = 0.001;
  Vec7 q = m.q_home_rad;
  q[1] = m.joints[1].q_max_rad - p.position_margin_rad - 0.01;  // 10 mrad from the band's edge
  Vec7 qd = Vec7::Zero();
  qd[1] = 0.55;  // needs 0.028 rad to stop at A2's 5.44 rad/s^2: more than the 0.01 left
  StreamCheck check(m, p, T);
  check.start(q - qd * T);  // the history that produced this velocity
  check.add(q);
  bool overrun = false;
  for (int k = 0; k < 400; ++k) {
    const LimitedCommand out = lim.apply(q, qd, Vec7::Zero(), T);
    overrun |= (out.flags & kLimitOverrun) != 0;
    const Vec7 accel = (out.qd_rad_s - qd) / T;
    ASSERT_TRUE((accel.cwiseAbs().array() <= lim.acceleration_limits().array() * (1 + 1e-9)).all())
        << "cycle " << k;
    q = out.q_rad;
    qd = out.qd_rad_s;
  }
  EXPECT_TRUE(overrun);
  EXPECT_NEAR(qd[1], 0.0, 1e-12);          // it did stop, at the acceleration limit
  EXPECT_LT(q[1], m.joints[1].q_max_rad);  // the margin gave, not the hard limit
}

TEST(JointLimiter, AJointBeyondItsBandNeverMovesFurtherOut) {
  const RobotModel m = iiwa7();
  const IkParams p;
  const JointLimiter lim(m, p);
  Vec7 q = m.q_home_rad;
  q[3] = m.joints[3].q_min_rad + 0.2 * p.position_margin_rad;  // inside the margin, at rest
  Vec7 qd = Vec7::Zero();
  Vec7 qd_des = Vec7::Zero();
  qd_des[3] = -3.0;  // further out
  for (int k = 0; k < 500; ++k) {
    const LimitedCommand out = lim.apply(q, qd, qd_des, 0.001);
    EXPECT_GE(out.q_rad[3], q[3] - 1e-15);
    q = out.q_rad;
    qd = out.qd_rad_s;
  }
  qd_des[3] = +1.0;  // back in: allowed
  const LimitedCommand back = lim.apply(q, qd, qd_des, 0.001);
  EXPECT_GT(back.q_rad[3], q[3]);
}

TEST(CommandStream, LimiterAndMonitorHoldEveryInequalityOverHundredThousandRandomCycles) {
  // Random task velocities (huge, NaN, infinite), random switches to braking (a fault's
  // fallback), starts near and beyond every limit: the monitor sees no violation and the
  // inequalities hold on every command.
  const RobotModel m = iiwa7();
  const IkParams p;
  const JointLimiter lim(m, p);
  std::mt19937_64 rng(20261215);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double T : kPeriods_s) {
    CommandMonitor monitor(m, p, T);
    StreamCheck check(m, p, T);
    Vec7 q, qd = Vec7::Zero();
    auto new_start = [&] {
      for (int i = 0; i < kJoints; ++i) {
        const Joint& j = m.joints[static_cast<std::size_t>(i)];
        const double r = u(rng);
        // A third of the joints start within 5 mrad of a limit or up to 5 mrad beyond the margin.
        if (r < 0.17)
          q[i] = j.q_max_rad - p.position_margin_rad + (u(rng) - 0.5) * 0.01;
        else if (r < 0.34)
          q[i] = j.q_min_rad + p.position_margin_rad + (u(rng) - 0.5) * 0.01;
        else
          q[i] = j.q_min_rad + (j.q_max_rad - j.q_min_rad) * (0.1 + 0.8 * u(rng));
      }
      qd.setZero();
      monitor.reset(q);
      check.start(q);
    };
    new_start();
    Vec7 qd_des = Vec7::Zero();
    bool braking = false;
    for (int k = 0; k < 100'000; ++k) {
      if (k % 5000 == 4999 && qd.cwiseAbs().maxCoeff() == 0.0)
        new_start();        // a new episode, at rest
      if (u(rng) < 0.02) {  // a new task command
        for (int i = 0; i < kJoints; ++i) qd_des[i] = (u(rng) - 0.5) * 20.0;
        const double r = u(rng);
        if (r < 0.05)
          qd_des[static_cast<int>(u(rng) * kJoints)] = kNaN;
        else if (r < 0.10)
          qd_des[static_cast<int>(u(rng) * kJoints)] = -kInf;
      }
      if (u(rng) < 0.001) braking = !braking;  // a fault's fallback: brake to rest
      const LimitedCommand out = lim.apply(q, qd, braking ? Vec7::Zero() : qd_des, T);
      Vec7 sent;
      ASSERT_EQ(monitor.check(out.q_rad, sent), kMonitorOk) << "T " << T << " cycle " << k;
      ASSERT_EQ(check.add(sent), 0) << "T " << T << " cycle " << k;
      ASSERT_EQ(out.flags & kLimitOverrun, 0) << "T " << T << " cycle " << k;
      q = sent;
      qd = out.qd_rad_s;
    }
    EXPECT_EQ(monitor.counters().violations, 0u);
    EXPECT_GE(monitor.counters().checked, 100'000u);
  }
}

// ---------------------------------------------------------------------------------------------
// The monitor alone.

TEST(CommandMonitor, CatchesAJumpWithAReportedVelocityOfZero) {
  const RobotModel m = iiwa7();
  CommandMonitor monitor(m, IkParams{}, 0.001);
  const Vec7 here = m.q_home_rad;
  monitor.reset(here);
  Vec7 sent;
  EXPECT_EQ(monitor.check(here, sent), kMonitorOk);
  Vec7 jump = here;
  jump[2] += 1.0;  // the review's case: home pose commanded from 1 rad away
  const std::uint8_t bad = monitor.check(jump, sent);
  EXPECT_TRUE(bad & kMonitorVelocity);
  EXPECT_TRUE(bad & kMonitorAcceleration);
  EXPECT_EQ(sent, here);  // replaced by the braking step: at rest, it stays
  EXPECT_EQ(monitor.counters().violations, 1u);
}

TEST(CommandMonitor, CatchesEachKindAndBrakesFromItsOwnHistory) {
  const RobotModel m = iiwa7();
  const IkParams p;
  const double T = 0.002;
  CommandMonitor monitor(m, p, T);
  Vec7 q = m.q_home_rad;
  monitor.reset(q);
  Vec7 sent;
  // Accelerate joint 0 at 90 % of its limit for a while: fine.
  const double a0 = 0.9 * m.joints[0].qdd_max_rad_s2 * p.acceleration_scale;
  double v = 0.0;
  for (int k = 0; k < 20; ++k) {
    v += a0 * T;
    q[0] += v * T;
    ASSERT_EQ(monitor.check(q, sent), kMonitorOk);
  }
  // Now double the acceleration: caught, and the substitute decelerates at the limit.
  Vec7 bad_q = q;
  bad_q[0] += (v + 2.0 * a0 * T) * T;
  EXPECT_EQ(monitor.check(bad_q, sent), kMonitorAcceleration);
  const double v_sent = (sent[0] - q[0]) / T;
  EXPECT_NEAR(v_sent, v - m.joints[0].qdd_max_rad_s2 * p.acceleration_scale * T, 1e-9);
  // Non-finite: caught.
  Vec7 nan_q = sent;
  nan_q[4] = kNaN;
  EXPECT_TRUE(monitor.check(nan_q, sent) & kMonitorNonFinite);
  EXPECT_TRUE(sent.allFinite());
  // Beyond the band, moving out: caught.
  CommandMonitor edge(m, p, T);
  Vec7 e = m.q_home_rad;
  e[5] = m.joints[5].q_max_rad - p.position_margin_rad;
  edge.reset(e);
  Vec7 out = e;
  out[5] += 1e-4;
  EXPECT_TRUE(edge.check(out, sent) & kMonitorPosition);
  EXPECT_EQ(edge.counters().position, 1u);
}

// ---------------------------------------------------------------------------------------------
// The executive, through every path.

// An arm whose states the test scripts: a robot that holds its own commanded position when not
// commanding, follows the commands when commanding, with measurement noise, NaNs, timeouts,
// session drops and safety stops on request. It records the commands the robot acts on.
class ScriptedArm final : public hal::Arm {
 public:
  ScriptedArm(testing::FakeClock& clock, hal::Nanos period) : clock_(clock), period_(period) {}
  hal::Status await_state(hal::ArmState& out, hal::Nanos) noexcept override {
    clock_.t += period_;
    position_before_ = position_now_;  // one call is one robot period
    position_now_ = state_.q_commanded_rad;
    if (timeout_next || timeouts > 0) {
      timeout_next = false;
      if (timeouts > 0) --timeouts;
      return hal::Status::kTimeout;
    }
    ++state_.seq;
    state_.stamp_ns = clock_.t;
    state_.q_rad.map() = state_.q_commanded_rad.map() + noise;
    state_.session = session;
    state_.safety = safety;
    state_.q_commanded_prev_rad = position_before_;
    out = state_;
    if (nan_next) {
      out.q_rad[nan_joint] = kNaN;
      nan_next = false;
    }
    return hal::Status::kOk;
  }
  hal::Status send(const hal::ArmCommand& cmd) noexcept override {
    if (cmd.reflected_seq != state_.seq) return hal::Status::kRejected;
    last = cmd.q_rad.map();
    ++sent;
    acted_on = state_.session == hal::SessionState::kCommandingActive;
    if (acted_on) state_.q_commanded_rad = cmd.q_rad;  // the robot follows only while commanding
    return hal::Status::kOk;
  }
  hal::Nanos period() const noexcept override { return period_; }

  void place(const Vec7& q) {
    state_.q_commanded_rad.map() = q;
    position_now_.map() = q;
    position_before_.map() = q;
  }
  [[nodiscard]] Vec7 robot_position() const { return state_.q_commanded_rad.map(); }

  Vec7 noise = Vec7::Zero();
  bool timeout_next = false;
  int timeouts = 0;  ///< this many in a row (an outage)
  bool nan_next = false;
  int nan_joint = 0;
  hal::SessionState session = hal::SessionState::kCommandingActive;
  hal::SafetyState safety = hal::SafetyState::kNormal;
  Vec7 last = Vec7::Zero();
  bool acted_on = false;
  long sent = 0;

 private:
  testing::FakeClock& clock_;
  hal::Nanos period_;
  hal::ArmState state_{};
  hal::Vec7 position_now_{}, position_before_{};
};

TEST(Executive, EveryPathKeepsTheStreamInsideTheLimitsOverHundredThousandCyclesAtEachPeriod) {
  // Episodes: the robot placed at rest at a random pose (joints near and beyond every limit), the
  // executive activated, then random faults at random cycles (NaN states, a NaN first state,
  // timeouts, session drops, safety stops, measurement noise big enough to trip the tracking
  // check), balls anywhere, and law gains that are random, huge, or NaN (non-finite task
  // commands). On the stream the robot acts on, the inequalities hold and the monitor counts 0.
  const RobotModel m = iiwa7();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const double T : kPeriods_s) {
    testing::FakeClock clock;
    const auto period_ns = static_cast<hal::Nanos>(std::llround(T * 1e9));
    ScriptedArm arm(clock, period_ns);
    std::uint64_t cycles = 0, episodes = 0, violations = 0, overruns = 0;
    std::array<std::uint64_t, kFaultKinds> seen{};
    while (cycles < 100'000) {
      ExecutiveParams params;
      if (u(rng) < 0.2) params.law.Kp = params.law.Kv = 50.0 * u(rng);
      const bool nan_law = u(rng) < 0.15;
      if (nan_law) params.law.K_theta = kNaN;  // the law's output goes non-finite
      if (u(rng) < 0.1) params.law.l = 1e6;    // absurd task speeds
      IkParams& ik = params.ik;
      Vec7 start;
      for (int i = 0; i < kJoints; ++i) {
        const Joint& j = m.joints[static_cast<std::size_t>(i)];
        const double r = u(rng);
        if (r < 0.15)
          start[i] = j.q_max_rad - ik.position_margin_rad + (u(rng) - 0.3) * 0.02;
        else if (r < 0.3)
          start[i] = j.q_min_rad + ik.position_margin_rad + (u(rng) - 0.7) * 0.02;
        else
          start[i] = m.q_home_rad[i] + (u(rng) - 0.5) * 1.0;
        if (nan_law) start[i] = m.q_home_rad[i] + (u(rng) - 0.5) * 0.02;  // juggles soon
        start[i] = std::clamp(start[i], j.q_min_rad, j.q_max_rad);
      }
      arm.place(start);
      arm.noise.setZero();
      arm.session = hal::SessionState::kCommandingActive;
      arm.safety = hal::SafetyState::kNormal;
      arm.nan_next = u(rng) < 0.2;  // a NaN first state
      arm.nan_joint = static_cast<int>(u(rng) * kJoints);
      testing::FakeBall ball(clock, nan_law ? 0.9 : 0.6 + 0.6 * u(rng),
                             nan_law ? 0.02 : (u(rng) - 0.5) * 0.6, 0.8 + u(rng),
                             nan_law ? 0.22 : 0.1 + 0.2 * u(rng));
      Executive exec(m, params, arm, ball, clock, nullptr);
      exec.activate();
      StreamCheck check(m, ik, T);
      check.start(arm.robot_position());
      const int length = 500 + static_cast<int>(u(rng) * 4000);
      for (int k = 0; k < length; ++k, ++cycles) {
        const double r = u(rng);
        if (r < 0.0005)
          arm.nan_next = true;
        else if (r < 0.0008)
          arm.timeout_next = true;
        else if (r < 0.0010)
          arm.timeouts = static_cast<int>(0.1 / T);  // an outage: arm timeout
        else if (r < 0.0012)
          arm.session = hal::SessionState::kMonitoringReady;
        else if (r < 0.0014)
          arm.safety = hal::SafetyState::kSafetyStop;
        else if (r < 0.0016)
          arm.noise.setConstant(0.3);  // tracking error
        const long sent_before = arm.sent;
        (void)exec.cycle();
        // Judged per robot period, as the robot applies it: every cycle is one period; a period
        // without a command the robot acts on (a timeout, a session that does not take
        // commands) is a hold, and the next command is judged against it.
        if (arm.sent != sent_before && arm.acted_on) {
          const int broken = check.add(arm.last);
          violations += static_cast<std::uint64_t>(broken);
          ASSERT_EQ(broken, 0) << "T " << T << " episode " << episodes << " cycle " << k;
        } else {
          check.hold();
        }
        if (exec.mode() == Mode::kStop) break;
      }
      overruns += exec.faults().count[static_cast<std::size_t>(Fault::kLimitOverrun)];
      for (std::size_t f = 0; f < kFaultKinds; ++f) seen[f] += exec.faults().count[f];
      EXPECT_EQ(exec.limit_violations(), 0u) << "T " << T << " episode " << episodes;
      ++episodes;
    }
    EXPECT_EQ(violations, 0u);
    EXPECT_EQ(overruns, 0u);  // every start was at rest: the band never had to give
    // The fault paths were really taken.
    for (const Fault f : {Fault::kNonFiniteState, Fault::kArmTimeout, Fault::kSessionLost,
                          Fault::kSafetyStop, Fault::kTrackingError, Fault::kNonFiniteCommand}) {
      EXPECT_GT(seen[static_cast<std::size_t>(f)], 0u) << to_string(f) << " at T " << T;
    }
  }
}

TEST(Executive, ANanFirstStateOneRadianFromHomeNeverCommandsHomeFromAfar) {
  // The review's case: the executive adopted the home pose as its command, and HOLD/STOP then sent
  // it wherever the arm was. Now the reference is the robot's own commanded position.
  const RobotModel m = iiwa7();
  for (const double T : kPeriods_s) {
    testing::FakeClock clock;
    ScriptedArm arm(clock, static_cast<hal::Nanos>(std::llround(T * 1e9)));
    Vec7 start = m.q_home_rad;
    start[0] += 1.0;  // 1 rad from home
    arm.place(start);
    arm.nan_next = true;
    testing::FakeBall ball(clock, 0.9, 0.02, 1.0, 0.22);
    const ExecutiveParams params;
    Executive exec(m, params, arm, ball, clock, nullptr);
    exec.activate();
    StreamCheck check(m, params.ik, T);
    check.start(start);
    const double one_step = m.joints[0].qdd_max_rad_s2 * params.ik.acceleration_scale * T * T;
    for (int k = 0; k < static_cast<int>(2.0 / T); ++k) {
      (void)exec.cycle();
      ASSERT_EQ(check.add(arm.last), 0) << "T " << T << " cycle " << k;
      EXPECT_LE((arm.last - start).cwiseAbs().maxCoeff(), one_step + 1e-12) << "cycle " << k;
    }
    EXPECT_EQ(exec.mode(), Mode::kStop);
    EXPECT_EQ(exec.faults().count[static_cast<std::size_t>(Fault::kNonFiniteState)], 1u);
    EXPECT_LE((arm.last - start).cwiseAbs().maxCoeff(), 1e-12);  // it never left
  }
}

TEST(Executive, NonFiniteLawOutputRaisesAFaultAndBrakesWithinTheLimits) {
  const RobotModel m = iiwa7();
  const double T = 0.001;
  testing::FakeClock clock;
  ScriptedArm arm(clock, 1'000'000);
  arm.place(m.q_home_rad);
  testing::FakeBall ball(clock, 0.9, 0.02, 1.0, 0.22);
  ExecutiveParams params;
  Executive exec(m, params, arm, ball, clock, nullptr);
  exec.activate();
  StreamCheck check(m, params.ik, T);
  check.start(m.q_home_rad);
  int k = 0;
  for (; k < 20000 && exec.mode() != Mode::kJuggling; ++k) {
    (void)exec.cycle();
    ASSERT_EQ(check.add(arm.last), 0);
  }
  ASSERT_EQ(exec.mode(), Mode::kJuggling);
  for (int j = 0; j < 300; ++j) {  // juggle a little so the paddle moves
    (void)exec.cycle();
    ASSERT_EQ(check.add(arm.last), 0);
  }
  // Corrupt the estimator's input: an observation at NaN. Either the estimator rejects it or the
  // fault is raised; then force a non-finite law output via the limiter-level path below.
  ExecutiveParams broken = params;
  broken.law.K_theta = kNaN;
  Executive nan_exec(m, broken, arm, ball, clock, nullptr);
  nan_exec.activate();
  StreamCheck check2(m, params.ik, T);
  check2.start(arm.robot_position());
  bool faulted = false;
  for (int j = 0; j < 30000 && nan_exec.mode() != Mode::kStop; ++j) {
    (void)nan_exec.cycle();
    ASSERT_EQ(check2.add(arm.last), 0) << "cycle " << j;
    faulted |= nan_exec.faults().has(Fault::kNonFiniteCommand);
  }
  EXPECT_TRUE(faulted);
  EXPECT_EQ(nan_exec.mode(), Mode::kStop);
  EXPECT_EQ(nan_exec.limit_violations(), 0u);
}

TEST(CommandMonitor, ADeliberatelyBrokenLimiterMakesItFireInTheLoop) {
  // The limiter swapped for one that allows three times the acceleration: the monitor, with the
  // configured limits, catches its commands, raises the fault, and what reaches the arm is the
  // monitor's own braking step, still inside the acceleration limit.
  const RobotModel m = iiwa7();
  const double T = 0.001;
  testing::FakeClock clock;
  ScriptedArm arm(clock, 1'000'000);
  Vec7 start = m.q_home_rad;
  start[0] += 0.5;
  start[3] -= 0.3;  // homing moves several joints hard
  arm.place(start);
  testing::FakeBall ball(clock, 0.9, 0.02, 1.0, 0.22);
  ExecutiveParams params;
  Executive exec(m, params, arm, ball, clock, nullptr);
  IkParams loose = params.ik;
  loose.acceleration_scale = 3.0;
  exec.replace_limiter_for_test(JointLimiter(m, loose));
  exec.activate();
  StreamCheck check(m, params.ik, T);
  check.start(start);
  for (int k = 0; k < 3000; ++k) {
    (void)exec.cycle();
    ASSERT_EQ(check.add(arm.last), 0) << "cycle " << k;
  }
  EXPECT_GT(exec.limit_violations(), 0u);
  EXPECT_GT(exec.monitor().counters().acceleration, 0u);
  EXPECT_TRUE(exec.faults().has(Fault::kCommandStreamViolation));
  EXPECT_EQ(exec.mode(), Mode::kStop);
}

}  // namespace
}  // namespace juggler::core
