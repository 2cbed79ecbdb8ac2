// The executive's reactions: homing, each fault kind reaching HOLD then STOP with commands that
// stay finite and inside the limits, and the bring-up modes (hold, home, their refusals).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "fake_hal.hpp"  // tests/support
#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

constexpr hal::Nanos kPeriod = 1'000'000;
constexpr double kDt = 1e-3;

RobotModel iiwa7() { return testing::shipped_model("iiwa7"); }

struct Rig {
  explicit Rig(const Vec7& q0, double ball_x = 0.9, double floor_z = 0.22)
      : model(iiwa7()),
        arm(clock, kPeriod, hal::Vec7::from(q0)),
        ball(clock, ball_x, 0.02, 1.0, floor_z),
        exec(model, params, arm, ball, clock, nullptr) {
    exec.activate();
  }
  Rig(const Vec7& q0, const ExecutiveParams& p)
      : model(iiwa7()),
        params(p),
        arm(clock, kPeriod, hal::Vec7::from(q0)),
        ball(clock, 0.9, 0.02, 1.0, 0.22),
        exec(model, params, arm, ball, clock, nullptr) {
    exec.activate();
  }
  // Runs until `done` or `max_cycles`, checking every command; returns the cycles run.
  int run(
      int max_cycles, const std::function<bool()>& done = [] { return false; }) {
    const JointLimiter& lim = exec.limiter();
    for (int k = 0; k < max_cycles; ++k) {
      const std::uint64_t timeouts_before = exec.timeouts();
      (void)exec.cycle();
      if (exec.timeouts() != timeouts_before) {
        qd_prev.setZero();  // the robot held through the timeout: it restarts from rest
        continue;
      }
      const Vec7 q = arm.last.q_rad.map();
      const Vec7 qd = exec.last_record().qd_cmd_rad_s.map();
      EXPECT_TRUE(q.allFinite());
      EXPECT_TRUE(lim.inside_position_limits(q));
      EXPECT_TRUE((qd.cwiseAbs().array() <= lim.velocity_limits().array() + 1e-9).all());
      EXPECT_TRUE(
          ((qd - qd_prev).cwiseAbs().array() <= lim.acceleration_limits().array() * kDt + 1e-9)
              .all())
          << "cycle " << k;
      qd_prev = qd;
      if (done()) return k + 1;
    }
    return max_cycles;
  }
  std::size_t count(Fault f) const { return exec.faults().count[static_cast<std::size_t>(f)]; }

  RobotModel model;
  ExecutiveParams params;
  testing::FakeClock clock;
  testing::FakeArm arm;
  testing::FakeBall ball;
  Executive exec;
  Vec7 qd_prev = Vec7::Zero();
};

TEST(Executive, HomesSmoothlyInsideTheLimitsThenWaitsForTheBall) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[0] += 0.4;
  q0[3] -= 0.3;
  q0[5] += 0.5;
  Rig rig(q0, /*ball_x=*/5.0);  // a ball far out of reach: it never comes into play
  EXPECT_EQ(rig.exec.mode(), Mode::kConnecting);
  const int cycles = rig.run(20000, [&] { return rig.exec.mode() == Mode::kWaitingForBall; });
  EXPECT_EQ(rig.exec.mode(), Mode::kWaitingForBall);
  EXPECT_GT(cycles, 300);  // limited: 0.5 rad cannot be covered in a blink
  EXPECT_LT(cycles, 10000);
  EXPECT_LT((rig.arm.last.q_rad.map() - rig.model.q_home_rad).cwiseAbs().maxCoeff(), 0.005);
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(Executive, JugglesAFakeBallWithoutFaults) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(3000);
  EXPECT_EQ(rig.exec.mode(), Mode::kJuggling);
  EXPECT_FALSE(rig.exec.faults().any());
}

// A ball predicted to land beyond the paddle rim's reach from the base axis (the model's) is
// refused: the arm stays at home, never juggling at it, and the refusal is counted once, when
// the ball has fallen to the paddle's height. One inside the rim's reach is juggled.
TEST(Executive, RefusesABallLandingBeyondTheRimsReachAndStaysHome) {
  const double rim_m = paddle_reach(iiwa7()).rim_m();
  {
    Rig rig(iiwa7().q_home_rad, /*ball_x=*/rim_m + 0.03, /*floor_z=*/-1.0);
    bool juggled = false;
    rig.run(600, [&] {  // the ball falls past the paddle's height at 0.4 s
      juggled = juggled || rig.exec.mode() == Mode::kJuggling;
      return false;
    });
    EXPECT_FALSE(juggled);
    EXPECT_EQ(rig.exec.mode(), Mode::kWaitingForBall);
    EXPECT_LT(rig.exec.estimate().position_m.z(), rig.exec.paddle_home_z());  // it fell past
    EXPECT_EQ(rig.exec.unreachable_balls(), 1u);
    EXPECT_TRUE(rig.exec.ball_refused());
    EXPECT_NEAR(rig.exec.unreachable_landing_m(), std::hypot(rim_m + 0.03, 0.02), 0.01);
    EXPECT_LT((rig.arm.last.q_rad.map() - rig.model.q_home_rad).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_FALSE(rig.exec.faults().any());
  }
  {
    Rig rig(iiwa7().q_home_rad, /*ball_x=*/rim_m - 0.05);
    rig.run(900, [&] { return rig.exec.mode() == Mode::kJuggling; });
    EXPECT_EQ(rig.exec.mode(), Mode::kJuggling);
    EXPECT_EQ(rig.exec.unreachable_balls(), 0u);
    EXPECT_FALSE(rig.exec.ball_refused());
  }
}

// `law.input_hold` (the paper's 20 Hz state as a zero-order hold): the law sees the estimate of
// the cycle a frame arrived in until the next frame; without it, the estimate of every cycle.
TEST(Executive, InputHoldShowsTheLawTheLastFramesEstimateUntilTheNext) {
  for (const bool hold : {false, true}) {
    ExecutiveParams p;
    p.law.mode = LawMode::kPaper;
    p.law.input_hold = hold;
    Rig rig(iiwa7().q_home_rad, p);
    rig.run(3000, [&] { return rig.exec.mode() == Mode::kJuggling; });
    ASSERT_EQ(rig.exec.mode(), Mode::kJuggling);
    int frames = 0, held_cycles = 0;
    hal::Nanos last_frame = rig.exec.estimate().last_observation_stamp;
    Vec3 at_frame = rig.exec.law_ball().position_m;
    for (int k = 0; k < 200 && rig.exec.mode() == Mode::kJuggling; ++k) {
      rig.run(1);
      const BallEstimate& e = rig.exec.estimate();
      const BallEstimate& seen = rig.exec.law_ball();
      if (!hold || e.last_observation_stamp != last_frame) {
        EXPECT_EQ(seen.position_m, e.position_m) << "cycle " << k;
        EXPECT_EQ(seen.velocity_mps, e.velocity_mps) << "cycle " << k;
        frames += e.last_observation_stamp != last_frame ? 1 : 0;
        last_frame = e.last_observation_stamp;
        at_frame = seen.position_m;
      } else {
        EXPECT_EQ(seen.position_m, at_frame) << "cycle " << k;  // held
        EXPECT_NE(e.position_m, at_frame) << "cycle " << k;     // while the estimate moves on
        ++held_cycles;
      }
    }
    EXPECT_GT(frames, 30) << "hold " << hold;  // the fake camera's 200 Hz over 0.2 s
    EXPECT_EQ(held_cycles > 100, hold) << "4 of every 5 cycles fall between frames";
  }
}

void expect_hold_then_stop(Rig& rig, Fault f) {
  const int to_hold = rig.run(50, [&] { return rig.exec.mode() == Mode::kHold; });
  EXPECT_EQ(rig.exec.mode(), Mode::kHold) << to_string(f);
  EXPECT_LE(to_hold, 2);
  EXPECT_GE(rig.count(f), 1u) << to_string(f);
  const int to_stop = rig.run(5000, [&] { return rig.exec.mode() == Mode::kStop; });
  EXPECT_EQ(rig.exec.mode(), Mode::kStop) << to_string(f);
  EXPECT_GE(to_stop * kDt, rig.params.supervisor.hold_duration_s - 2 * kDt);
  // Frozen in STOP: the command no longer moves.
  const Vec7 q_stop = rig.arm.last.q_rad.map();
  rig.run(100);
  EXPECT_EQ((rig.arm.last.q_rad.map() - q_stop).norm(), 0.0);
}

TEST(Executive, NonFiniteStateHoldsThenStops) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  ASSERT_EQ(rig.exec.mode(), Mode::kJuggling);
  rig.arm.nan_next = true;
  expect_hold_then_stop(rig, Fault::kNonFiniteState);
}

TEST(Executive, SessionLossHoldsThenStops) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  rig.arm.session = hal::SessionState::kMonitoringReady;
  expect_hold_then_stop(rig, Fault::kSessionLost);
}

TEST(Executive, SafetyStopHoldsThenStops) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  rig.arm.safety = hal::SafetyState::kSafetyStop;
  expect_hold_then_stop(rig, Fault::kSafetyStop);
}

TEST(Executive, TrackingErrorHoldsThenStops) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  rig.arm.lag_rad = 0.3;  // the arm no longer follows
  expect_hold_then_stop(rig, Fault::kTrackingError);
}

TEST(Executive, ArmSilenceBeyondTheTimeoutStopsAtOnce) {
  // A silent arm cannot be sent anything, so there is nothing left to brake (the robot holds by
  // itself when commands stop): the timeout goes straight to STOP and the loop ends.
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  const auto ms = static_cast<int>(rig.params.supervisor.arm_timeout_s * 1000.0);
  rig.arm.timeouts = ms / 2;  // shorter than the timeout: tolerated
  rig.run(ms / 2 + 5);
  EXPECT_FALSE(rig.exec.faults().any());
  EXPECT_EQ(rig.exec.timeouts(), static_cast<std::uint64_t>(ms / 2));
  const Vec7 q_last = rig.arm.last.q_rad.map();
  rig.arm.timeouts = 100 * ms;  // the robot is gone
  int cycles = 0;
  CycleOutcome out = CycleOutcome::kRunning;
  while (out == CycleOutcome::kRunning && cycles < 10 * ms) {
    out = rig.exec.cycle();
    ++cycles;
  }
  EXPECT_EQ(out, CycleOutcome::kStopped);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_EQ(rig.count(Fault::kArmTimeout), 1u);
  EXPECT_LE(cycles, ms + 2);                    // within the timeout and a cycle
  EXPECT_EQ(rig.arm.last.q_rad.map(), q_last);  // nothing was sent meanwhile
}

// What the robot did is the truth: after a period it held, the next command starts from the
// robot's reported position at rest, never along the executive's own trajectory.
TEST(Executive, AHeldPeriodRestartsFromTheRobotsPositionAtRest) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[0] += 0.5;
  Rig rig(q0, /*ball_x=*/5.0);
  rig.run(400);  // homing, at speed
  ASSERT_EQ(rig.exec.mode(), Mode::kHoming);
  ASSERT_GT(rig.exec.last_record().qd_cmd_rad_s.map().cwiseAbs().maxCoeff(), 0.1);
  const Vec7 p = rig.arm.last.q_rad.map();  // applied: where the robot stands now
  rig.arm.hold_next = 1;
  (void)rig.exec.cycle();  // this answer is not applied: the robot holds at p
  const Vec7 not_applied = rig.arm.last.q_rad.map();
  (void)rig.exec.cycle();  // the state shows the hold
  const Vec7 next = rig.arm.last.q_rad.map();
  const double T = kDt;
  const JointLimiter& lim = rig.exec.limiter();
  // The old stream continued from the answer that was never applied (a double step); now the
  // next command starts from p at rest: one step from rest, within a_max T^2.
  EXPECT_GT((not_applied - p).cwiseAbs().maxCoeff(), 1e-4);
  const Vec7 step = next - p;
  EXPECT_TRUE((step.cwiseAbs().array() <= lim.acceleration_limits().array() * T * T + 1e-12).all())
      << step.transpose();
  EXPECT_EQ(rig.exec.periods_rebased(), 1u);
  EXPECT_EQ(rig.exec.limit_violations(), 0u);
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(Executive, StatesFurtherApartThanTheArmTimeoutHoldBraking) {
  // The robot's counter jumped 100 periods (100 ms > the 50 ms arm timeout): the loop or the link
  // stalled while the robot held. Named, and the arm holds, braking.
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  rig.arm.skip_seq = 100;
  expect_hold_then_stop(rig, Fault::kStateGap);
  EXPECT_EQ(rig.exec.state_gaps(), 1u);
}

TEST(Executive, AnImplausibleRobotHistoryIsNotAdoptedAndHolds) {
  // A robot that reports having moved 0.5 rad in one period: not adopted as the history.
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  ExecutiveParams p;
  hal::ArmState s{};
  // Drive the core step directly with a state whose last two periods are 0.5 rad apart.
  Executive exec(rig.model, p, rig.arm, rig.ball, rig.clock, nullptr);
  exec.activate();
  s.session = hal::SessionState::kCommandingActive;
  s.quality = hal::ConnectionQuality::kExcellent;
  s.safety = hal::SafetyState::kNormal;
  s.q_rad = hal::Vec7::from(rig.model.q_home_rad);
  s.q_commanded_rad = s.q_commanded_prev_rad = s.q_rad;
  hal::ArmCommand cmd{};
  for (std::uint32_t k = 1; k <= 3; ++k) {
    s.seq = k;
    ASSERT_TRUE(exec.compute(s, {}, cmd));
  }
  s.seq = 4;
  s.q_commanded_prev_rad = s.q_commanded_rad;
  s.q_commanded_rad[2] += 0.5;
  ASSERT_TRUE(exec.compute(s, {}, cmd));
  EXPECT_TRUE(exec.faults().has(Fault::kImplausibleState));
  EXPECT_LT(std::abs(cmd.q_rad[2] - rig.model.q_home_rad[2]), 1e-6)
      << "not continued from the report";
}

TEST(Executive, AnOrderlyEndBrakesToRestHoldsTheSettleTimeThenStops) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[0] += 0.5;
  q0[3] -= 0.4;
  Rig rig(q0, /*ball_x=*/5.0);
  rig.run(400);  // homing at speed
  ASSERT_GT(rig.exec.last_record().qd_cmd_rad_s.map().cwiseAbs().maxCoeff(), 0.1);
  rig.exec.request_end();
  int cycles = 0, at_rest = 0;
  CycleOutcome out = CycleOutcome::kRunning;
  const JointLimiter& lim = rig.exec.limiter();
  Vec7 prev = rig.exec.last_record().qd_cmd_rad_s.map();
  while (out == CycleOutcome::kRunning && cycles < 5000) {
    out = rig.exec.cycle();
    const Vec7 qd = rig.exec.last_record().qd_cmd_rad_s.map();
    EXPECT_TRUE(
        ((qd - prev).cwiseAbs().array() <= lim.acceleration_limits().array() * kDt + 1e-9).all())
        << "cycle " << cycles;
    at_rest = qd.cwiseAbs().maxCoeff() < 1e-9 ? at_rest + 1 : 0;
    prev = qd;
    ++cycles;
  }
  EXPECT_EQ(out, CycleOutcome::kStopped);
  EXPECT_FALSE(rig.exec.faults().any()) << "an orderly end is no fault";
  const int settle = static_cast<int>(rig.params.supervisor.end_settle_s / kDt);
  EXPECT_GE(at_rest, settle - 1) << "held at rest for the settle time before STOP";
  EXPECT_LE(at_rest, settle + 2);
}

TEST(Executive, BallLostGoesHomeAndWaits) {
  Rig rig(iiwa7().q_home_rad);
  rig.run(1000);
  ASSERT_EQ(rig.exec.mode(), Mode::kJuggling);
  rig.ball.visible = false;
  const int lost = rig.run(2000, [&] { return rig.exec.mode() == Mode::kBallLost; });
  EXPECT_EQ(rig.exec.mode(), Mode::kBallLost);
  // Stale for the timeout (after a few missing frames make the track stale).
  EXPECT_NEAR(lost * kDt, rig.params.supervisor.ball_lost_timeout_s, 0.05);
  rig.run(5000, [&] { return rig.exec.mode() == Mode::kWaitingForBall; });
  EXPECT_EQ(rig.exec.mode(), Mode::kWaitingForBall);
  EXPECT_EQ(rig.exec.supervisor().balls_lost(), 1u);
  EXPECT_FALSE(rig.exec.faults().any());
}

class CountingSink final : public hal::TelemetrySink {
 public:
  void record(const hal::CycleRecord& c) noexcept override {
    ++cycles;
    last = c;
  }
  int cycles = 0;
  hal::CycleRecord last{};
};

TEST(Executive, HandsEveryAnsweredCycleToTheTelemetrySink) {
  const RobotModel model = iiwa7();
  testing::FakeClock clock;
  testing::FakeArm arm(clock, kPeriod, hal::Vec7::from(model.q_home_rad));
  testing::FakeBall ball(clock, 0.9, 0.02, 1.0, 0.22);
  CountingSink sink;
  Executive exec(model, ExecutiveParams{}, arm, ball, clock, &sink);
  exec.activate();
  for (int k = 0; k < 500; ++k) (void)exec.cycle();
  arm.timeout_next = true;  // a cycle without a state records nothing
  (void)exec.cycle();
  EXPECT_EQ(sink.cycles, 500);
  EXPECT_EQ(sink.last.seq, 500u);
  EXPECT_EQ(sink.last.mode, static_cast<std::uint8_t>(exec.mode()));
  EXPECT_EQ(sink.last.q_cmd_rad.map(), arm.last.q_rad.map());
}

ExecutiveParams params_for(RunMode mode, double speed_override = 1.0) {
  ExecutiveParams p;
  p.mode.mode = mode;
  p.mode.speed_override = speed_override;
  return p;
}

// The bring-up modes (control.mode): an arm that starts in MONITORING_READY (commands not in
// effect) and enters COMMANDING_ACTIVE after `monitoring_cycles`; every cycle's command kept, the
// peak commanded speed and the heap allocations counted.
struct ModeRig : Rig {
  ModeRig(const Vec7& q0, const ExecutiveParams& p, int monitoring_cycles = 50)
      : Rig(q0, p), monitoring_left(monitoring_cycles) {
    arm.session = hal::SessionState::kMonitoringReady;
  }
  // Runs until `done` or `max_cycles` or STOP; returns the cycles run.
  int run_mode(
      int max_cycles, const std::function<bool()>& done = [] { return false; }) {
    const std::uint64_t before = alloc::count();
    int k = 0;
    for (; k < max_cycles; ++k) {
      if (monitoring_left-- == 0) arm.session = hal::SessionState::kCommandingActive;
      if (exec.cycle() == CycleOutcome::kStopped) {
        ++k;
        break;
      }
      const Vec7 qd = exec.last_record().qd_cmd_rad_s.map();
      for (int i = 0; i < kJoints; ++i) {
        peak_speed_ratio =
            std::max(peak_speed_ratio,
                     std::abs(qd[i]) / model.joints[static_cast<std::size_t>(i)].qd_max_rad_s);
      }
      commands.push_back(arm.last.q_rad.map());
      if (done()) {
        ++k;
        break;
      }
    }
    allocations += alloc::count() - before;
    return k;
  }

  int monitoring_left;
  double peak_speed_ratio = 0.0;
  std::uint64_t allocations = 0;
  std::vector<Vec7> commands;
};

Vec7 away_from_home(double d) {
  Vec7 q = iiwa7().q_home_rad;
  for (int i = 0; i < kJoints; ++i) q[i] += (i % 2 == 0 ? d : -d);
  return q;
}

TEST(RunModes, HoldCommandsTheRobotsCommandedPositionAtEntryNotTheMeasuredOne) {
  const Vec7 q0 = away_from_home(0.3);
  ModeRig rig(q0, params_for(RunMode::kHold));
  rig.arm.lag_rad = 0.01;  // a servo that sags: measured A1 = commanded + 0.01
  rig.commands.reserve(3000);
  rig.run_mode(3000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStanding);
  EXPECT_FALSE(rig.exec.faults().any());
  ASSERT_EQ(rig.commands.size(), 3000U);
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);  // exactly, every cycle
  EXPECT_EQ(rig.exec.start_q(), q0);
  EXPECT_EQ(rig.allocations, 0U);
  // The orderly end: HOLD at rest, then STOP, still at the entry position.
  rig.exec.request_end();
  rig.run_mode(2000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.faults().any());
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);
}

TEST(RunModes, HomeMovesAtTheSpeedOverrideAndEndsSettledAtHome) {
  const Vec7 q0 = away_from_home(0.5);
  ModeRig rig(q0, params_for(RunMode::kHome, 0.1));
  rig.commands.reserve(20000);
  const int cycles = rig.run_mode(20000, [&] { return rig.exec.goal_reached(); });
  EXPECT_TRUE(rig.exec.goal_reached()) << "after " << cycles << " cycles";
  EXPECT_EQ(rig.exec.mode(), Mode::kAtHome);
  EXPECT_FALSE(rig.exec.faults().any());
  EXPECT_LE((rig.commands.back() - rig.model.q_home_rad).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(rig.exec.home_error_rad(), 1e-3);
  // 0.1 of the limiter's 0.95 of each limit, and near it (not a crawl).
  EXPECT_LE(rig.peak_speed_ratio, 0.1 * 0.95 + 1e-9);
  EXPECT_GE(rig.peak_speed_ratio, 0.09);
  EXPECT_EQ(rig.allocations, 0U);
  rig.exec.request_end();
  rig.run_mode(2000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(RunModes, HomeWithAFullOverrideIsFasterThanAtTenPercent) {
  ModeRig slow(away_from_home(0.3), params_for(RunMode::kHome, 0.1));
  ModeRig fast(away_from_home(0.3), params_for(RunMode::kHome, 1.0));
  const int slow_cycles = slow.run_mode(20000, [&] { return slow.exec.goal_reached(); });
  const int fast_cycles = fast.run_mode(20000, [&] { return fast.exec.goal_reached(); });
  EXPECT_TRUE(slow.exec.goal_reached() && fast.exec.goal_reached());
  EXPECT_LT(fast_cycles, slow_cycles);
  EXPECT_GT(fast.peak_speed_ratio, 0.5);
}

TEST(RunModes, HomeRefusesAStartTooFarBeforeAnyMotion) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[1] -= 0.7;  // the default limit is 0.6 rad
  ModeRig rig(q0, params_for(RunMode::kHome, 0.1));
  rig.run_mode(3000);
  EXPECT_EQ(rig.count(Fault::kHomeStartTooFar), 1U);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.goal_reached());
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);
  EXPECT_EQ(rig.allocations, 0U);
}

TEST(RunModes, HomeAcceptsAStartWithinAPerJointDistance) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[1] -= 0.7;
  ExecutiveParams p = params_for(RunMode::kHome, 0.1);
  p.mode.home_max_start_distance_rad[1] = 0.8;
  ModeRig rig(q0, p);
  rig.run_mode(20000, [&] { return rig.exec.goal_reached(); });
  EXPECT_TRUE(rig.exec.goal_reached());
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(RunModes, JuggleIsRefusedInT1AndT2WithoutMotion) {
  for (const hal::OperationMode op : {hal::OperationMode::kT1, hal::OperationMode::kT2}) {
    const Vec7 q0 = away_from_home(0.2);  // juggle would home first: any motion shows
    ModeRig rig(q0, params_for(RunMode::kJuggle));
    rig.arm.operation_mode = op;
    rig.run_mode(3000);
    EXPECT_EQ(rig.count(Fault::kTestOperationMode), 1U) << hal::to_string(op);
    EXPECT_EQ(rig.exec.mode(), Mode::kStop);
    EXPECT_EQ(rig.exec.operation_mode(), op);
    for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);
    EXPECT_EQ(rig.allocations, 0U);
  }
}

TEST(RunModes, HoldAndHomeRunInT1AndJuggleInAutOrUnknown) {
  {
    ModeRig rig(away_from_home(0.2), params_for(RunMode::kHold));
    rig.arm.operation_mode = hal::OperationMode::kT1;
    rig.run_mode(1000);
    EXPECT_EQ(rig.exec.mode(), Mode::kStanding);
    EXPECT_FALSE(rig.exec.faults().any());
  }
  {
    ModeRig rig(away_from_home(0.2), params_for(RunMode::kHome, 0.1));
    rig.arm.operation_mode = hal::OperationMode::kT2;
    rig.run_mode(20000, [&] { return rig.exec.goal_reached(); });
    EXPECT_TRUE(rig.exec.goal_reached());
    EXPECT_FALSE(rig.exec.faults().any());
  }
  for (const hal::OperationMode op :
       {hal::OperationMode::kAutomatic, hal::OperationMode::kUnknown}) {
    ModeRig rig(away_from_home(0.2), params_for(RunMode::kJuggle));
    rig.arm.operation_mode = op;
    rig.run_mode(20000, [&] { return rig.exec.mode() == Mode::kWaitingForBall; });
    EXPECT_EQ(rig.exec.mode(), Mode::kWaitingForBall) << hal::to_string(op);
    EXPECT_FALSE(rig.exec.faults().any());
  }
}

TEST(RunModes, AFaultInAModeHoldsThenStops) {
  ModeRig rig(away_from_home(0.2), params_for(RunMode::kHold));
  rig.run_mode(500);
  ASSERT_EQ(rig.exec.mode(), Mode::kStanding);
  rig.arm.session = hal::SessionState::kMonitoringReady;  // the robot leaves commanding
  rig.monitoring_left = -1000000;
  rig.run_mode(2000);
  EXPECT_GE(rig.count(Fault::kSessionLost), 1U);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
}

}  // namespace
}  // namespace juggler::core
