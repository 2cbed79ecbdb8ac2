// The in-process HAL backend: the arm's protocol, lock-step time, shutdown, the camera wiring.
#include "juggler/sim/backend.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>

#include "shipped_model.hpp"  // tests/support

namespace juggler::sim {
namespace {

const core::RobotModel& iiwa7() {
  static const core::RobotModel m = testing::shipped_model("iiwa7");
  return m;
}

hal::ArmCommand answer(const hal::ArmState& s, const core::Vec7& q) {
  hal::ArmCommand c{};
  c.reflected_seq = s.seq;
  c.q_rad.map() = q;
  return c;
}

TEST(SimArm, FirstStateIsTheInitialOneAtTimeZero) {
  SimBackend be(iiwa7(), Scenario{}, 0.001);
  hal::ArmState s{};
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  EXPECT_EQ(s.stamp_ns, 0);
  EXPECT_EQ(be.clock.now(), 0);
  EXPECT_EQ(s.q_rad.eig(), iiwa7().q_home_rad);
  EXPECT_EQ(s.q_commanded_rad.eig(), iiwa7().q_home_rad);
  EXPECT_EQ(s.session, hal::SessionState::kCommandingActive);
  EXPECT_EQ(s.quality, hal::ConnectionQuality::kExcellent);
  EXPECT_EQ(s.safety, hal::SafetyState::kNormal);
  EXPECT_EQ(s.tau_external_Nm.eig(), core::Vec7::Zero());
  EXPECT_GT(std::abs(s.tau_measured_Nm[1]), 1.0);  // holding the arm against gravity
  EXPECT_EQ(be.arm.period(), 1'000'000);
}

TEST(SimArm, AdvancesOnePeriodPerStateInLockStep) {
  SimBackend be(iiwa7(), Scenario{}, 0.002);
  hal::ArmState s{};
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  const std::uint32_t seq0 = s.seq;
  for (int k = 1; k <= 50; ++k) {
    ASSERT_EQ(be.arm.send(answer(s, s.q_commanded_rad.eig())), hal::Status::kOk);
    ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
    EXPECT_EQ(s.stamp_ns, k * 2'000'000);
    EXPECT_EQ(be.clock.now(), s.stamp_ns);
    EXPECT_EQ(be.plant.time_ns(), s.stamp_ns);
    EXPECT_EQ(s.seq, seq0 + static_cast<std::uint32_t>(k));
  }
}

TEST(SimArm, RejectsAStaleSeqOrANonFiniteCommand) {
  SimBackend be(iiwa7(), Scenario{}, 0.001);
  hal::ArmState s{};
  const core::Vec7 home = iiwa7().q_home_rad;
  EXPECT_EQ(be.arm.send(answer(s, home)), hal::Status::kRejected);  // before any state
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  hal::ArmCommand stale = answer(s, home);
  stale.reflected_seq = s.seq - 1;
  EXPECT_EQ(be.arm.send(stale), hal::Status::kRejected);
  core::Vec7 bad = home;
  bad[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(be.arm.send(answer(s, bad)), hal::Status::kRejected);
  bad[4] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(be.arm.send(answer(s, bad)), hal::Status::kRejected);
  EXPECT_EQ(be.arm.stats().rejected_seq, 2u);
  EXPECT_EQ(be.arm.stats().rejected_nonfinite, 2u);
  EXPECT_EQ(be.arm.stats().commands, 0u);
  // The rejected commands never reached the plant.
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  EXPECT_EQ(s.q_commanded_rad.eig(), home);
  EXPECT_EQ(be.arm.stats().held, 1u);
}

TEST(SimArm, FollowsCommandsAndHoldsTheLastOne) {
  SimBackend be(iiwa7(), Scenario{}, 0.001);
  hal::ArmState s{};
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  core::Vec7 q = iiwa7().q_home_rad;
  for (int k = 0; k < 200; ++k) {  // 0.2 rad/s on A1 for 0.2 s
    q[0] += 0.2 * 0.001;
    ASSERT_EQ(be.arm.send(answer(s, q)), hal::Status::kOk);
    ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
    EXPECT_EQ(s.q_commanded_rad.eig(), q);
  }
  for (int k = 0; k < 200; ++k) ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);  // no sends
  EXPECT_EQ(be.arm.stats().held, 200u);
  EXPECT_NEAR(s.q_rad[0], q[0], 1e-5);
  EXPECT_EQ(s.q_commanded_rad.eig(), q);
}

TEST(SimArm, ShutsDownAfterTheEndTime) {
  SimBackend be(iiwa7(), Scenario{}, 0.001, 0.010);
  hal::ArmState s{};
  int states = 0;
  while (be.arm.await_state(s, 0) == hal::Status::kOk) {
    ++states;
    (void)be.arm.send(answer(s, s.q_commanded_rad.eig()));
    ASSERT_LT(states, 100);
  }
  EXPECT_EQ(states, 11);  // t = 0, 1, ..., 10 ms
  EXPECT_EQ(s.stamp_ns, 10'000'000);
  EXPECT_EQ(be.arm.await_state(s, 0), hal::Status::kShutdown);
  EXPECT_EQ(be.arm.send(answer(s, s.q_commanded_rad.eig())), hal::Status::kRejected);
}

TEST(SimArm, DeactivateEndsTheRun) {
  SimBackend be(iiwa7(), Scenario{}, 0.001);
  hal::ArmState s{};
  ASSERT_EQ(be.arm.await_state(s, 0), hal::Status::kOk);
  be.arm.deactivate();
  EXPECT_EQ(be.arm.await_state(s, 0), hal::Status::kShutdown);
}

TEST(SimArm, CameraSamplesTheBallAsTheArmSteps) {
  Scenario sc;
  sc.camera.rate_hz = 100.0;
  sc.camera.latency_s = 0.02;
  sc.camera.noise_m = 0.0;
  sc.camera.dropout_probability = 0.0;
  auto be = make_backend(iiwa7(), sc, 0.001);
  hal::ArmState s{};
  std::array<hal::BallObservation, 8> buf{};
  int received = 0;
  for (int k = 0; k <= 500; ++k) {
    ASSERT_EQ(be->arm.await_state(s, 0), hal::Status::kOk);
    const int n = be->camera.poll(buf);
    ASSERT_GE(n, 0);
    for (int i = 0; i < n; ++i) {
      const hal::BallObservation& o = buf[static_cast<std::size_t>(i)];
      EXPECT_EQ(s.stamp_ns - o.capture_stamp_ns, 20'000'000);
      ++received;
    }
    if (n > 0) {
      // The newest delivered sample is where the ball was at its capture (noise 0).
      EXPECT_LT(buf[0].position_m.eig().z(), sc.ball.start_position_m.z() + 1e-12);
    }
    ASSERT_EQ(be->arm.send(answer(s, s.q_commanded_rad.eig())), hal::Status::kOk);
  }
  EXPECT_EQ(received, 49);  // captures at 0..480 ms delivered by 500 ms
  EXPECT_EQ(buf[0].position_m.eig().x(), sc.ball.start_position_m.x());  // falls straight down
}

TEST(SimArm, SameScenarioSameRun) {
  auto run = [](std::uint64_t seed) {
    Scenario sc;
    sc.seed = seed;
    auto be = make_backend(iiwa7(), sc, 0.001);
    hal::ArmState s{};
    std::array<hal::BallObservation, 8> buf{};
    std::vector<double> trace;
    for (int k = 0; k < 800; ++k) {
      EXPECT_EQ(be->arm.await_state(s, 0), hal::Status::kOk);
      const int n = be->camera.poll(buf);
      for (int i = 0; i < n; ++i) trace.push_back(buf[static_cast<std::size_t>(i)].position_m[2]);
      for (int i = 0; i < 7; ++i) trace.push_back(s.q_rad[static_cast<std::size_t>(i)]);
      core::Vec7 q = iiwa7().q_home_rad;
      q[1] += 0.1 * std::sin(0.01 * k);
      EXPECT_EQ(be->arm.send(answer(s, q)), hal::Status::kOk);
    }
    return trace;
  };
  const auto a = run(5);
  const auto b = run(5);
  const auto c = run(6);
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);  // the camera noise differs
}

}  // namespace
}  // namespace juggler::sim
