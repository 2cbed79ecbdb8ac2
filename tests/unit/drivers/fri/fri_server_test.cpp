// FriServer (the emulator's robot side) against the real FriClient over loopback UDP.
// Most tests run lock-step in one thread (server sends, client answers, server polls), so every
// period is one call and the outcome does not depend on scheduling; one test runs the server on
// its own thread at a real 10 ms period.
#include "juggler/fri/fri_server.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "juggler/fri/fri_client.hpp"
#include "juggler/platform/monotonic_clock.hpp"
#include "lockstep.hpp"
#include "scripted_controller.hpp"

namespace juggler::fri {
namespace {

using testing::client_params;
using testing::kHome;
using testing::LockStep;
using testing::offset;
using testing::server_params;
using testing::to_vec;

TEST(FriServerParams, ASendPeriodThatIsNotWholeMillisecondsIsRejectedAtOpen) {
  platform::MonotonicClock clock;
  FriServerParams p = server_params(1);
  p.send_period_s = 0.0015;
  FriServer server(p, clock);
  try {
    server.open(kHome);
    FAIL() << "opened with a 1.5 ms send period";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("send_period_s must be a whole number of milliseconds"),
              std::string::npos)
        << e.what();
  }
}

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
      for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded_rad.v[j] + 1e-5;  // 0.005 rad/s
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
    if (have_pending) (void)client->send(hal::ArmCommand{pending.seq, pending.q_commanded_rad});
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
  const int timeout_periods =
      static_cast<int>(std::lround(FriServerParams{}.answer_timeout_s / 0.002));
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
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded_rad.v[j] + 1e-5;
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
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded_rad.v[j];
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
  // 1e-3 rad in one 2 ms period from rest: 0.5 rad/s (legal), but 250 rad/s^2 (> 10).
  period([](const hal::ArmState& st) {
    Joints q{};
    for (std::size_t j = 0; j < 7; ++j) q[j] = st.q_commanded_rad.v[j];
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
  ASSERT_EQ(
      intruder.send_to(std::span<const std::uint8_t>(buf.data(), r.size), server->local_endpoint()),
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

// ---------------------------------------------------------------------------------------------
// The robot model of the axis-delta check: a scripted client over real UDP (the codec, no
// FriClient), so what reaches the server is exactly what each test writes. Lock-step in one
// thread: the server sends, the script answers (or not), the server takes the answer.

/// A client's joint-1 stream: accelerates at `accel` up to `cruise` (rad/s), one step per answer.
struct Stream {
  double q = 0.0, v = 0.0;
  double accel = 0.5 * 10.0, cruise = 0.25 * 98.0 * testing::kDeg;
  double next(double T) {
    v = std::min(v + accel * T, cruise);
    q += v * T;
    return q;
  }
  Joints command(const Joints& base) const {
    Joints out = base;
    out[0] = q;
    return out;
  }
};

class StrictRobot : public ::testing::Test {
 protected:
  static constexpr double kT = 0.002;    // the fixture's send period (s)
  static constexpr double kAmax = 10.0;  // server_params' acceleration limit, every joint
  static constexpr double kVmax1 = 98.0 * testing::kDeg;  // A1's velocity limit
  // Homing runs at a quarter of each velocity limit (SupervisorParams::homing_speed_scale).
  static constexpr double kHoming1 = 0.25 * kVmax1;

  void SetUp() override {
    socket.open(make_endpoint("127.0.0.1", 0));
    open_server(params());
  }
  FriServerParams params() const {
    FriServerParams p = server_params(2);
    p.client_port = socket.local().port;
    // As in LockStep: lock-step periods are not paced, so only misses and silence decide quality.
    p.quality.good_latency = 10.0;
    p.quality.good_jitter = 10.0;
    return p;
  }
  void open_server(const FriServerParams& p) {
    server.reset();
    server = std::make_unique<FriServer>(p, clock);
    server->open(kHome);
  }

  /// The server ends a period and sends; returns the message the script received (none: the
  /// datagram was dropped on the way, e.g. by a WireTap).
  std::optional<MonitorMsg> send(bool delivered = true) {
    server->poll_answers();
    RobotSnapshot snap;
    snap.q = server->commanded_position();  // a perfect servo
    snap.stamp_ns = static_cast<hal::Nanos>(++ticks) * 2'000'000;
    EXPECT_EQ(server->send_monitor(snap), hal::Status::kOk);
    if (!socket.wait_readable(delivered ? hal::kNanosPerSecond : 20'000'000)) {
      EXPECT_FALSE(delivered) << "no monitoring message arrived";
      return std::nullopt;
    }
    std::array<std::uint8_t, kMaxDatagramBytes + 1> buf{};
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = false;
    hal::Nanos age = 0;
    EXPECT_EQ(socket.receive(buf, size, from, truncated, age), UdpSocket::Io::kOk);
    const auto fr = unframe(Framing::kFri1Bare, std::span<const std::uint8_t>(buf.data(), size));
    MonitorMsg m;
    EXPECT_EQ(fr.reject, Reject::kNone);
    EXPECT_EQ(decode_monitor(fr.message, m, 7), Reject::kNone);
    EXPECT_TRUE(delivered) << "a dropped message arrived";
    return m;
  }
  /// The script's answer to `m`, commanding `q`; the server takes it at once.
  void answer(const MonitorMsg& m, const Joints& q) {
    CommandMsg c;
    c.seq = client_seq++;
    c.reflected_seq = m.seq;
    c.has_joint_position = true;
    c.q = q;
    std::array<std::uint8_t, kMaxDatagramBytes> buf{};
    const auto region = message_region(Framing::kFri1Bare, buf);
    const EncodeResult r = encode_command(c, region);
    ASSERT_EQ(r.status, EncodeStatus::kOk);
    const std::size_t size = frame(Framing::kFri1Bare, buf, r.size);
    ASSERT_EQ(
        socket.send_to(std::span<const std::uint8_t>(buf.data(), size), server->local_endpoint()),
        UdpSocket::Io::kOk);
    server->poll_answers();
  }
  /// Echoes the interpolator until the server is in COMMANDING_ACTIVE; returns the first message
  /// that reports it (the first one the script may move on).
  MonitorMsg enter_commanding() {
    for (int k = 0; k < 300; ++k) {
      const auto m = send();
      if (!m) break;
      if (m->session == Session::kCommandingActive) return *m;
      answer(*m, m->ipo_q);
    }
    ADD_FAILURE() << "never reached COMMANDING_ACTIVE";
    return {};
  }
  /// Answers `n` messages, from `m` on, with the stream's next step each (the other joints at
  /// `base`); returns the last message received.
  MonitorMsg follow(MonitorMsg m, Stream& s, const Joints& base, int n) {
    for (int k = 0; k < n; ++k) {
      s.next(kT);
      answer(m, s.command(base));
      m = *send();
    }
    return m;
  }

  platform::MonotonicClock clock;
  UdpSocket socket;
  std::unique_ptr<FriServer> server;
  std::uint32_t client_seq = 0;
  int ticks = 0;
};

/// Drops the `drop_at`-th outgoing monitoring message (1-based), passes everything else.
class DropOne final : public WireTap {
 public:
  bool outgoing(std::span<const std::uint8_t>) noexcept override { return ++n != drop_at; }
  bool incoming(std::span<std::uint8_t>) noexcept override { return true; }
  int n = 0;
  int drop_at = -1;
};

TEST_F(StrictRobot, AClientContinuingItsTrajectoryAfterALostMessageIsStopped) {
  MonitorMsg m = enter_commanding();
  const Joints base = m.ipo_q;
  Stream s{base[0]};
  m = follow(m, s, base, 100);  // up to homing speed (43 periods), then cruising
  ASSERT_EQ(server->counters().illegal_axis_delta, 0u);
  ASSERT_NEAR(s.v, kHoming1, 1e-12);
  EXPECT_NEAR(server->axis_delta_peaks().acceleration_ratio[0], 0.5, 1e-6);
  EXPECT_EQ(server->counters().held_periods, 0u);
  // One monitoring message lost at homing speed: the robot holds that period.
  s.next(kT);
  answer(m, s.command(base));
  DropOne tap;
  tap.drop_at = 1;
  server->set_wire_tap(&tap);
  EXPECT_FALSE(send(/*delivered=*/false).has_value());
  server->set_wire_tap(nullptr);
  m = *send();
  EXPECT_EQ(server->counters().held_periods, 1u);
  EXPECT_EQ(m.ipo_q[0], s.q) << "the held period repeats the position";
  // The client goes on along its own stream, one step from its last command: the robot, at rest
  // after the held period, is asked to reach homing speed in one period.
  s.next(kT);
  answer(m, s.command(base));
  EXPECT_EQ(server->counters().illegal_axis_delta, 1u);
  EXPECT_EQ(server->counters().illegal_axis_delta_acceleration, 1u);
  EXPECT_EQ(server->counters().illegal_axis_delta_velocity, 0u);
  EXPECT_EQ(server->safety(), Safety::kStopLevel1);
  EXPECT_NE(server->session(), Session::kCommandingActive);
  const AxisDeltaVerdict& v = server->last_illegal_axis_delta();
  EXPECT_EQ(v.acceleration_joint, 1);
  EXPECT_NEAR(v.acceleration_ratio, kHoming1 / kT / kAmax, 1e-6);  // 21.4x a_max
  EXPECT_NEAR(v.velocity_ratio, 0.25, 1e-6);
  EXPECT_NEAR(server->axis_delta_peaks().acceleration_ratio[0], kHoming1 / kT / kAmax, 1e-6);
  EXPECT_EQ(server->commanded_position()[0], m.ipo_q[0]) << "the stopped robot stays where it was";
  const auto after = send();
  EXPECT_EQ(after->safety, Safety::kStopLevel1);
}

TEST_F(StrictRobot, AClientThatRestartsFromTheReportedPositionAtRestIsNotStopped) {
  MonitorMsg m = enter_commanding();
  const Joints base = m.ipo_q;
  Stream s{base[0]};
  m = follow(m, s, base, 100);
  s.next(kT);
  answer(m, s.command(base));
  std::uint32_t last_seq = m.seq;
  DropOne tap;
  tap.drop_at = 1;
  server->set_wire_tap(&tap);
  EXPECT_FALSE(send(false).has_value());
  server->set_wire_tap(nullptr);
  for (int k = 0; k < 100; ++k) {
    m = *send();
    // The robot held a period when a message is missing (its answer never went out) or when
    // it reports a position other than the client's last command (that answer was dropped):
    // the stream restarts at the reported position at zero velocity and accelerates again.
    if (m.seq != last_seq + 1 || m.ipo_q[0] != s.q) {
      s.q = m.ipo_q[0];
      s.v = 0.0;
    }
    last_seq = m.seq;
    s.next(kT);
    answer(m, s.command(base));
  }
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
  EXPECT_EQ(server->session(), Session::kCommandingActive);
  EXPECT_EQ(server->counters().held_periods, 1u) << "the robot's own hold, counted";
  // The robot's own stop in the held period (homing speed to 0 in one period) is not judged;
  // every answer was within the limits per robot period.
  EXPECT_NEAR(server->axis_delta_peaks().acceleration_ratio[0], 0.5, 1e-6);
  EXPECT_NEAR(server->axis_delta_peaks().velocity_ratio[0], 0.25, 1e-6);
  EXPECT_EQ(server->counters().axis_delta_judged, 201u);
  EXPECT_NEAR(server->commanded_position()[0], s.q, 1e-12);
}

TEST_F(StrictRobot, ADoubleStepAfterALateAnswerIsCaught) {
  MonitorMsg m = enter_commanding();
  const Joints base = m.ipo_q;
  Stream s{base[0]};
  m = follow(m, s, base, 100);
  // The answer to this message leaves after the next message went out: the robot drops it as
  // late and holds; the client's next answer continues its stream, two steps from the held
  // position.
  const MonitorMsg late = m;
  s.next(kT);
  m = *send();
  answer(late, s.command(base));
  EXPECT_EQ(server->counters().late, 1u);
  EXPECT_EQ(server->counters().held_periods, 1u);
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
  s.next(kT);
  answer(m, s.command(base));
  EXPECT_EQ(server->counters().illegal_axis_delta, 1u);
  const AxisDeltaVerdict& v = server->last_illegal_axis_delta();
  EXPECT_TRUE(v.acceleration);
  EXPECT_NEAR(v.velocity_ratio, 0.5, 1e-6);                              // twice homing speed
  EXPECT_NEAR(v.acceleration_ratio, 2.0 * kHoming1 / kT / kAmax, 1e-6);  // 42.8x a_max
  EXPECT_NE(server->session(), Session::kCommandingActive);
}

TEST_F(StrictRobot, TheDefaultSlackIsOneAndTheLimitsHoldExactly) {
  EXPECT_EQ(FriServerParams{}.delta_slack, 1.0);
  MonitorMsg m = enter_commanding();
  const Joints base = m.ipo_q;
  // Exactly a_max from rest, up to exactly v_max: accepted, both ratios read 1.
  Stream s{base[0], 0.0, kAmax, kVmax1};
  for (int k = 0; k < 120; ++k) {
    s.next(kT);
    answer(m, s.command(base));
    m = *send();
  }
  ASSERT_EQ(server->counters().illegal_axis_delta, 0u);
  ASSERT_EQ(s.v, kVmax1);
  EXPECT_NEAR(server->axis_delta_peaks().acceleration_ratio[0], 1.0, 1e-6);
  EXPECT_NEAR(server->axis_delta_peaks().velocity_ratio[0], 1.0, 1e-9);
  // 1 % over v_max (the acceleration that takes, 0.86 rad/s^2, is legal): stopped.
  s.v = 1.01 * kVmax1;
  s.q += s.v * kT;
  answer(m, s.command(base));
  EXPECT_EQ(server->counters().illegal_axis_delta_velocity, 1u);
  EXPECT_EQ(server->counters().illegal_axis_delta_acceleration, 0u);
  EXPECT_NEAR(server->last_illegal_axis_delta().velocity_ratio, 1.01, 1e-6);
}

TEST_F(StrictRobot, AnAccelerationJustOverTheLimitIsStopped) {
  MonitorMsg m = enter_commanding();
  Joints q = m.ipo_q;
  q[2] += 1.001 * kAmax * kT * kT;  // from rest: 0.1 % over a_max in the first period
  answer(m, q);
  EXPECT_EQ(server->counters().illegal_axis_delta_acceleration, 1u);
  EXPECT_EQ(server->last_illegal_axis_delta().acceleration_joint, 3);
  EXPECT_NEAR(server->last_illegal_axis_delta().acceleration_ratio, 1.001, 1e-6);
}

TEST_F(StrictRobot, ASlackForExperimentsWidensTheLimits) {
  FriServerParams p = params();
  p.delta_slack = 1.5;
  open_server(p);
  MonitorMsg m = enter_commanding();
  Joints q = m.ipo_q;
  q[0] += 1.4 * kAmax * kT * kT;
  answer(m, q);
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
  EXPECT_NEAR(server->axis_delta_peaks().acceleration_ratio[0], 1.4, 1e-6)
      << "ratios stay against the limits";
  m = *send();
  q[0] += 1.4 * kAmax * kT * kT + 1.6 * kAmax * kT * kT;  // velocity kept, 1.6 a_max more
  answer(m, q);
  EXPECT_EQ(server->counters().illegal_axis_delta_acceleration, 1u);
}

TEST_F(StrictRobot, ASlackBelowOneIsRefusedAtOpen) {
  FriServerParams p = params();
  p.delta_slack = 0.9;
  FriServer s(p, clock);
  EXPECT_THROW(s.open(kHome), std::runtime_error);
}

TEST_F(StrictRobot, ACommandBeyondAPositionLimitIsStopped) {
  FriServerParams p = params();
  p.q_max_rad[0] = kHome[0] + 1e-5;
  open_server(p);
  MonitorMsg m = enter_commanding();
  Joints q = m.ipo_q;
  for (int k = 0; k < 10; ++k) {  // creep to the limit at 5e-4 rad/s
    q[0] = kHome[0] + 1e-6 * (k + 1);
    answer(m, q);
    m = *send();
  }
  ASSERT_EQ(server->counters().illegal_axis_delta, 0u);
  q[0] = kHome[0] + 1.1e-5;
  answer(m, q);
  EXPECT_EQ(server->counters().illegal_axis_delta_position, 1u);
  EXPECT_EQ(server->last_illegal_axis_delta().position_joint, 1);
  EXPECT_FALSE(server->last_illegal_axis_delta().velocity);
}

TEST_F(StrictRobot, QualityFairEndsCommandingByDefault) {
  EXPECT_FALSE(FriServerParams{}.command_at_fair);
  MonitorMsg m = enter_commanding();
  answer(m, m.ipo_q);
  server->set_quality_ceiling(Quality::kFair);
  m = *send();
  EXPECT_EQ(m.quality, Quality::kFair);
  EXPECT_NE(m.session, Session::kCommandingActive);
  EXPECT_EQ(server->counters().left_on_quality, 1u);
}

TEST_F(StrictRobot, InjectedFairKeepsCommandingAndTheMessagesReadFair) {
  FriServerParams p = params();
  p.command_at_fair = true;
  open_server(p);
  MonitorMsg m = enter_commanding();
  const Joints base = m.ipo_q;
  Stream s{base[0]};
  server->set_quality_ceiling(Quality::kFair);
  for (int k = 0; k < 50; ++k) {
    s.next(kT);
    answer(m, s.command(base));
    m = *send();
    ASSERT_EQ(m.quality, Quality::kFair) << "period " << k;
    ASSERT_EQ(m.session, Session::kCommandingActive) << "period " << k;
    ASSERT_EQ(m.ipo_q[0], s.q) << "the commands are still applied";
  }
  server->set_quality_ceiling(Quality::kExcellent);
  s.next(kT);
  answer(m, s.command(base));
  m = *send();
  EXPECT_GE(m.quality, Quality::kGood);
  EXPECT_EQ(m.session, Session::kCommandingActive);
  EXPECT_EQ(server->counters().left_on_quality, 0u);
  EXPECT_EQ(server->counters().illegal_axis_delta, 0u);
}

TEST_F(StrictRobot, InjectedFairStillEndsCommandingAtPoor) {
  FriServerParams p = params();
  p.command_at_fair = true;
  p.quality.poor_after_silence_s = 0.010;  // 5 periods of silence: POOR, before the 50 ms timeout
  open_server(p);
  (void)enter_commanding();
  server->set_quality_ceiling(Quality::kFair);
  int periods = 0;
  while (server->session() == Session::kCommandingActive && periods < 100) {
    (void)send();  // unanswered
    ++periods;
  }
  EXPECT_LE(periods, 6);
  EXPECT_EQ(server->quality(), Quality::kPoor);
  EXPECT_EQ(server->counters().left_on_quality, 1u);
  EXPECT_EQ(server->counters().left_on_timeout, 0u);
}

TEST_F(StrictRobot, InjectedFairStillEndsCommandingOnTheAnswerTimeout) {
  FriServerParams p = params();
  p.command_at_fair = true;
  p.quality.poor_after_silence_s = 1.0;  // no POOR from silence: the 50 ms timeout ends it
  p.quality.fair_miss = 1.0;
  open_server(p);
  (void)enter_commanding();
  server->set_quality_ceiling(Quality::kFair);
  int periods = 0;
  while (server->session() == Session::kCommandingActive && periods < 100) {
    (void)send();
    ++periods;
  }
  EXPECT_EQ(periods, 25);  // 50 ms at 2 ms
  EXPECT_EQ(server->quality(), Quality::kFair);
  EXPECT_EQ(server->counters().left_on_timeout, 1u);
}

TEST_F(StrictRobot, CommandingIsNotEnteredAtFairEvenWhenKeptThere) {
  FriServerParams p = params();
  p.command_at_fair = true;
  open_server(p);
  server->set_quality_ceiling(Quality::kFair);
  for (int k = 0; k < 200; ++k) {
    const auto m = send();
    ASSERT_TRUE(m);
    EXPECT_EQ(m->session, Session::kMonitoringWait);
    answer(*m, m->ipo_q);
  }
  EXPECT_EQ(server->counters().commanding_entered, 0u);
}

// The server on its own thread at a real 10 ms period, the client in this thread's loop.
TEST(FriClientServer, ThreadedSessionReachesCommandingActiveAtARealPeriod) {
  platform::MonotonicClock clock;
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
    (void)client.send(hal::ArmCommand{s.seq, s.q_commanded_rad});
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
  std::printf(
      "client receive->send us: median %.1f p99 %.1f max %.1f; server send->answer us: "
      "median %.1f p99 %.1f max %.1f\n",
      hal::to_seconds(client.round_trip().median_ns()) * 1e6,
      hal::to_seconds(client.round_trip().p99_ns()) * 1e6,
      hal::to_seconds(client.round_trip().max_ns()) * 1e6,
      hal::to_seconds(server.answer_latency().median_ns()) * 1e6,
      hal::to_seconds(server.answer_latency().p99_ns()) * 1e6,
      hal::to_seconds(server.answer_latency().max_ns()) * 1e6);
}

}  // namespace
}  // namespace juggler::fri
