// The bring-up modes (control.mode): hold commands the robot's position at the first commanding
// state, held constant; home moves to the home pose at the speed override and reaches its goal;
// the refusals (juggle in T1/T2, a home start too far) hold before any motion. The whole cycle
// allocates nothing on every path.
#include <gtest/gtest.h>

#include <functional>

#include "fake_hal.hpp"  // tests/support
#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

constexpr hal::Nanos kPeriod = 1'000'000;

RobotModel iiwa7() { return testing::shipped_model("iiwa7"); }

ExecutiveParams params_for(RunMode mode, double speed_override = 1.0) {
  ExecutiveParams p;
  p.mode.mode = mode;
  p.mode.speed_override = speed_override;
  return p;
}

// An arm that starts in MONITORING_READY (commands not in effect) and enters COMMANDING_ACTIVE
// after `monitoring_cycles`; a ball far out of reach.
struct ModeRig {
  ModeRig(const Vec7& q0, const ExecutiveParams& p, int monitoring_cycles = 50)
      : model(iiwa7()),
        params(p),
        arm(clock, kPeriod, hal::Vec7::from(q0)),
        ball(clock, 5.0, 0.0, 1.0, 0.22),
        exec(model, params, arm, ball, clock, nullptr),
        monitoring_left(monitoring_cycles) {
    arm.session = hal::SessionState::kMonitoringReady;
    exec.activate();
  }
  // Runs until `done` or `max_cycles`; returns the cycles run. Counts heap allocations.
  int run(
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
  std::uint32_t count(Fault f) const { return exec.faults().count[static_cast<std::size_t>(f)]; }

  RobotModel model;
  ExecutiveParams params;
  testing::FakeClock clock;
  testing::FakeArm arm;
  testing::FakeBall ball;
  Executive exec;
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
  rig.run(3000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStanding);
  EXPECT_FALSE(rig.exec.faults().any());
  ASSERT_EQ(rig.commands.size(), 3000U);
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);  // exactly, every cycle
  EXPECT_EQ(rig.exec.start_q(), q0);
  EXPECT_EQ(rig.allocations, 0U);
  // The orderly end: HOLD at rest, then STOP, still at the entry position.
  rig.exec.request_end();
  rig.run(2000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.faults().any());
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);
}

TEST(RunModes, HomeMovesAtTheSpeedOverrideAndEndsSettledAtHome) {
  const Vec7 q0 = away_from_home(0.5);
  ModeRig rig(q0, params_for(RunMode::kHome, 0.1));
  rig.commands.reserve(20000);
  const int cycles = rig.run(20000, [&] { return rig.exec.goal_reached(); });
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
  rig.run(2000);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(RunModes, HomeWithAFullOverrideIsFasterThanAtTenPercent) {
  ModeRig slow(away_from_home(0.3), params_for(RunMode::kHome, 0.1));
  ModeRig fast(away_from_home(0.3), params_for(RunMode::kHome, 1.0));
  const int slow_cycles = slow.run(20000, [&] { return slow.exec.goal_reached(); });
  const int fast_cycles = fast.run(20000, [&] { return fast.exec.goal_reached(); });
  EXPECT_TRUE(slow.exec.goal_reached() && fast.exec.goal_reached());
  EXPECT_LT(fast_cycles, slow_cycles);
  EXPECT_GT(fast.peak_speed_ratio, 0.5);
}

TEST(RunModes, HomeRefusesAStartTooFarBeforeAnyMotion) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[1] += 0.7;  // the default limit is 0.6 rad
  ModeRig rig(q0, params_for(RunMode::kHome, 0.1));
  rig.run(3000);
  EXPECT_EQ(rig.count(Fault::kHomeStartTooFar), 1U);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
  EXPECT_FALSE(rig.exec.goal_reached());
  for (const Vec7& q : rig.commands) ASSERT_EQ(q, q0);
  EXPECT_EQ(rig.allocations, 0U);
}

TEST(RunModes, HomeAcceptsAStartWithinAPerJointDistance) {
  Vec7 q0 = iiwa7().q_home_rad;
  q0[1] += 0.7;
  ExecutiveParams p = params_for(RunMode::kHome, 0.1);
  p.mode.home_max_start_distance_rad[1] = 0.8;
  ModeRig rig(q0, p);
  rig.run(20000, [&] { return rig.exec.goal_reached(); });
  EXPECT_TRUE(rig.exec.goal_reached());
  EXPECT_FALSE(rig.exec.faults().any());
}

TEST(RunModes, JuggleIsRefusedInT1AndT2WithoutMotion) {
  for (const hal::OperationMode op : {hal::OperationMode::kT1, hal::OperationMode::kT2}) {
    const Vec7 q0 = away_from_home(0.2);  // juggle would home first: any motion shows
    ModeRig rig(q0, params_for(RunMode::kJuggle));
    rig.arm.operation_mode = op;
    rig.run(3000);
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
    rig.run(1000);
    EXPECT_EQ(rig.exec.mode(), Mode::kStanding);
    EXPECT_FALSE(rig.exec.faults().any());
  }
  {
    ModeRig rig(away_from_home(0.2), params_for(RunMode::kHome, 0.1));
    rig.arm.operation_mode = hal::OperationMode::kT2;
    rig.run(20000, [&] { return rig.exec.goal_reached(); });
    EXPECT_TRUE(rig.exec.goal_reached());
    EXPECT_FALSE(rig.exec.faults().any());
  }
  for (const hal::OperationMode op :
       {hal::OperationMode::kAutomatic, hal::OperationMode::kUnknown}) {
    ModeRig rig(away_from_home(0.2), params_for(RunMode::kJuggle));
    rig.arm.operation_mode = op;
    rig.run(20000, [&] { return rig.exec.mode() == Mode::kWaitingForBall; });
    EXPECT_EQ(rig.exec.mode(), Mode::kWaitingForBall) << hal::to_string(op);
    EXPECT_FALSE(rig.exec.faults().any());
  }
}

TEST(RunModes, AFaultInAModeHoldsThenStops) {
  ModeRig rig(away_from_home(0.2), params_for(RunMode::kHold));
  rig.run(500);
  ASSERT_EQ(rig.exec.mode(), Mode::kStanding);
  rig.arm.session = hal::SessionState::kMonitoringReady;  // the robot leaves commanding
  rig.monitoring_left = -1000000;
  rig.run(2000);
  EXPECT_GE(rig.count(Fault::kSessionLost), 1U);
  EXPECT_EQ(rig.exec.mode(), Mode::kStop);
}

TEST(Supervisor, TheBringUpModesWalkTheirOwnPaths) {
  SupervisorInputs in;
  in.dt_s = 0.001;
  Supervisor hold;
  hold.reset(RunMode::kHold);
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kConnecting);
  in.commanding_active = true;
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kStanding);
  in.at_home = true;
  in.ball_tracked = in.ball_in_play = true;
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kStanding);  // never homes, never juggles

  Supervisor home;
  home.reset(RunMode::kHome);
  in.at_home = false;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kHoming);
  in.at_home = true;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kAtHome);
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kAtHome);  // never waits for a ball
  home.request_end();
  in.at_rest = true;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kHold);
}

}  // namespace
}  // namespace juggler::core
