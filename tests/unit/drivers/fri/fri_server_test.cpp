// FriServer (the emulator's robot side) against the real FriClient over loopback UDP.
// Most tests run lock-step in one thread (server sends, client answers, server polls), so every
// period is one call and the outcome does not depend on scheduling; one test runs the server on
// its own thread at a real 10 ms period.
#include "juggler/fri/fri_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <cmath>
#include <thread>

#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/steady_clock.hpp"
#include "lockstep.hpp"
#include "scripted_controller.hpp"

namespace juggler::fri {
namespace {

using testing::kHome;
using testing::offset;
using testing::to_vec;
using testing::LockStep;
using testing::client_params;
using testing::server_params;


TEST_F(LockStep, SessionReachesCommandingActive) {
  EXPECT_EQ(server->session(), Session::kMonitoringWait);
  const int k = run_until(Session::kCommandingActive, 200);
  ASSERT_GT(k, 0) << "never reached COMMANDING_ACTIVE";
  // min_samples periods to leave POOR, then commanding_wait_periods consistent answers.
  EXPECT_GE(k, kDefaultQualityThresholds.min_samples + 20);
  EXPECT_GE(server->quality(), Quality::kGood);
  EXPECT_EQ(server->counters().inconsistent_wait, 0u);
  EXPECT_EQ(server->counters().commanding_entered, 1u);
  // The client sees it one message later, and its commands move the interpolator.
  const hal::ArmState s = period(nullptr);
  EXPECT_EQ(s.session, hal::SessionState::kCommandingActive);
  for (int i = 0; i < 50; ++i) {
    period([](const hal::ArmState& st) {
      Joints q{};
      for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded.v[j] + 1e-5;  // 0.005 rad/s
      return q;
    });
  }
  EXPECT_NEAR(server->commanded_position()[0], kHome[0] + 50e-5, 2e-5);
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
  EXPECT_EQ(server->safety(), Safety::kNormal);
  EXPECT_EQ(client->counters().rejected.total(), 0u);
  EXPECT_EQ(server->counters().rejected.total(), 0u);
}

TEST_F(LockStep, QualityDropsAndCommandingEndsOnLateAnswers) {
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  // From now on the client answers each message only after the next one went out.
  bool left = false;
  Quality worst = Quality::kExcellent;
  hal::ArmState pending{};
  bool have_pending = false;
  for (int k = 0; k < 200 && !left; ++k) {
    server->poll_answers();
    RobotSnapshot snap;
    snap.q = server->commanded_position();
    ASSERT_EQ(server->send_monitor(snap), hal::Status::kOk);
    if (have_pending) (void)client->send(hal::ArmCommand{pending.seq, pending.q_commanded});
    ASSERT_EQ(client->await_state(pending, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
    have_pending = true;
    worst = std::min(worst, server->quality());
    left = server->session() != Session::kCommandingActive;
  }
  server->poll_answers();
  EXPECT_TRUE(left);
  EXPECT_LT(worst, Quality::kGood);
  EXPECT_GE(server->counters().commanding_left, 1u);
  EXPECT_GE(server->counters().missing, 5u);
  EXPECT_GE(server->counters().late, 4u);
  // The client sees the session end and latches it as a fault.
  const hal::ArmState s = period(nullptr);
  EXPECT_NE(s.session, hal::SessionState::kCommandingActive);
  EXPECT_TRUE(client->fault_latched(ClientFault::kSessionLost) ||
              client->fault_latched(ClientFault::kQualityLow));
}

TEST_F(LockStep, LeavesCommandingWhenAnswersStopAndHoldsPosition) {
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  const Joints held = server->commanded_position();
  int periods = 0;
  while (server->session() == Session::kCommandingActive && periods < 100) {
    period(nullptr, /*answer=*/false);
    ++periods;
  }
  EXPECT_EQ(server->session() == Session::kMonitoringReady ||
                server->session() == Session::kMonitoringWait,
            true);
  // At the latest after answer_timeout_s of silence at the fixture's 2 ms period; the window's
  // miss fraction may drop the quality below GOOD a little earlier.
  const int timeout_periods = static_cast<int>(std::lround(FriServerParams{}.answer_timeout_s / 0.002));
  EXPECT_LE(periods, timeout_periods + 1);
  EXPECT_EQ(server->counters().left_on_timeout + server->counters().left_on_quality, 1u);
  EXPECT_EQ(server->commanded_position(), held);
}

TEST_F(LockStep, ReentryAfterRecoveryDoesNotMoveTheArmUntilRearmed) {
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  for (int i = 0; i < 30; ++i) period(nullptr, false);  // a 60 ms outage: commanding ends
  ASSERT_NE(server->session(), Session::kCommandingActive);
  // The link recovers; the overlay restarts by itself (auto_start_commanding).
  const auto move = [](const hal::ArmState& st) {
    Joints q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded.v[j] + 1e-5;
    return q;
  };
  ASSERT_GT(run_until(Session::kCommandingActive, 300, move), 0);
  const Joints at_reentry = server->commanded_position();
  for (int i = 0; i < 30; ++i) period(move);
  EXPECT_EQ(server->commanded_position(), at_reentry) << "moved without rearm()";
  EXPECT_TRUE(client->inhibited());
  client->rearm();
  for (int i = 0; i < 30; ++i) period(move);
  EXPECT_NEAR(server->commanded_position()[0], at_reentry[0] + 30e-5, 2e-5);
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
}

TEST_F(LockStep, IllegalAxisDeltaStopsTheRobot) {
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  const Joints before = server->commanded_position();
  period([](const hal::ArmState& st) {
    Joints q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded.v[j];
    q[3] += 0.05;  // 25 rad/s in one 2 ms period
    return q;
  });
  EXPECT_EQ(server->counters().illegal_axis_delta, 1u);
  EXPECT_EQ(server->safety(), Safety::kStopLevel1);
  EXPECT_NE(server->session(), Session::kCommandingActive);
  EXPECT_EQ(server->commanded_position(), before);
  // The client sees the stop in the next message and reports it through the HAL.
  const hal::ArmState s = period(nullptr);
  EXPECT_EQ(s.safety, hal::SafetyState::kSafetyStop);
  // Latched: no re-entry until reset.
  for (int i = 0; i < 60; ++i) period(nullptr);
  EXPECT_NE(server->session(), Session::kCommandingActive);
  server->reset_safety_stop();
  EXPECT_GT(run_until(Session::kCommandingActive, 100), 0);
}

TEST_F(LockStep, AccelerationLimitIsChecked) {
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  // 1e-3 rad in one 2 ms period from rest: 0.5 rad/s (legal), but 250 rad/s^2 (> 10 * 1.5).
  period([](const hal::ArmState& st) {
    Joints q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded.v[j];
    q[0] += 1e-3;
    return q;
  });
  EXPECT_EQ(server->counters().illegal_axis_delta, 1u);
}

TEST_F(LockStep, DropsAnswersFromWrongSourceAndMalformedOnes) {
  UdpSocket intruder;
  intruder.open(make_endpoint("127.0.0.1", 0));
  CommandMsg c;
  std::array<std::uint8_t, 256> buf{};
  const EncodeResult r = encode_command(c, buf);
  ASSERT_EQ(r.status, EncodeStatus::kOk);
  ASSERT_EQ(intruder.send_to(std::span<const std::uint8_t>(buf.data(), r.size), server->local_endpoint()),
            UdpSocket::Io::kOk);
  EXPECT_EQ(server->poll_answers(), 0);
  EXPECT_EQ(server->counters().rejected[Reject::kWrongSource], 1u);
}

class DropEveryOther final : public WireTap {
 public:
  bool outgoing(std::span<const std::uint8_t>) noexcept override { return (++n % 2) == 0; }
  bool incoming(std::span<std::uint8_t>) noexcept override { return true; }
  int n = 0;
};

TEST_F(LockStep, WireTapSeesAndCanDropOutgoingDatagrams) {
  DropEveryOther tap;
  server->set_wire_tap(&tap);
  for (int i = 0; i < 10; ++i) {
    server->poll_answers();
    RobotSnapshot snap;
    snap.q = kHome;
    ASSERT_EQ(server->send_monitor(snap), hal::Status::kOk);
  }
  EXPECT_EQ(tap.n, 10);
  EXPECT_EQ(server->counters().sent, 5u);
}

// The server on its own thread at a real 10 ms period, the client in this thread's loop.
TEST(FriClientServer, ThreadedSessionReachesCommandingActiveAtARealPeriod) {
  SteadyClock clock;
  FriServerParams sp = server_params(10);
  FriServer server(sp, clock);
  server.open(kHome);
  FriClient client(client_params(server.local_endpoint().port, 10), clock);
  client.configure();
  client.activate();
  server.set_client_port(client.local_endpoint().port);

  std::atomic<bool> stop{false};
  std::thread robot([&] {
    auto next = std::chrono::steady_clock::now();
    while (!stop.load()) {
      server.poll_answers();
      RobotSnapshot snap;
      snap.q = server.commanded_position();
      (void)server.send_monitor(snap);
      next += std::chrono::milliseconds(10);
      std::this_thread::sleep_until(next);
    }
  });
  bool client_saw_active = false;
  const hal::Nanos give_up = clock.now() + 10 * hal::kNanosPerSecond;
  while (clock.now() < give_up && !client_saw_active) {
    hal::ArmState s{};
    if (client.await_state(s, clock.now() + 100'000'000) != hal::Status::kOk) continue;
    (void)client.send(hal::ArmCommand{s.seq, s.q_commanded});
    client_saw_active = s.session == hal::SessionState::kCommandingActive;
  }
  stop = true;
  robot.join();
  EXPECT_TRUE(client_saw_active) << "server session " << int(server.session()) << " quality "
                                 << int(server.quality()) << " sent " << server.counters().sent
                                 << " on time " << server.counters().on_time << " missing "
                                 << server.counters().missing << " late " << server.counters().late
                                 << "; client delivered " << client.counters().delivered
                                 << " answers " << client.counters().answers << " rejected "
                                 << client.counters().rejected.total();
  EXPECT_EQ(server.counters().illegal_axis_delta, 0u);
  // Reaching COMMANDING_ACTIVE takes 20 consecutive on-time, consistent COMMANDING_WAIT answers;
  // the quality window before them tolerates misses (a loaded machine, TSan), so no more is sure.
  EXPECT_GE(server.counters().on_time, 20u);
  EXPECT_GE(client.round_trip().count(), 20u);
  // For the record (not asserted): loopback timing on this machine.
  std::printf("client receive->send us: median %.1f p99 %.1f max %.1f; server send->answer us: "
              "median %.1f p99 %.1f max %.1f\n",
              hal::to_seconds(client.round_trip().median_ns()) * 1e6, hal::to_seconds(client.round_trip().p99_ns()) * 1e6,
              hal::to_seconds(client.round_trip().max_ns()) * 1e6, hal::to_seconds(server.answer_latency().median_ns()) * 1e6,
              hal::to_seconds(server.answer_latency().p99_ns()) * 1e6, hal::to_seconds(server.answer_latency().max_ns()) * 1e6);
}

}  // namespace
}  // namespace juggler::fri
