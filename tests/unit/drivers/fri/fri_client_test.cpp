// FriClient against a scripted controller over real UDP on loopback: one test per client rule.
#include "juggler/fri/fri_client.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "scripted_controller.hpp"

namespace juggler::fri {
namespace {

using testing::JumpClock;
using testing::kDeg;
using testing::kHome;
using testing::make_monitor;
using testing::offset;
using testing::ScriptedController;
using testing::to_vec;

FriClientParams test_params(std::uint16_t controller_port) {
  // The wire monitor's own tests use the iiwa 7's velocity limits (iiwa_limits below).
  return testing::loopback_client_params(controller_port, 0.005);
}

/// The iiwa 7's velocity limits and 10 rad/s^2, the core's fractions (0.95, 1.0).
void iiwa_limits(FriClientParams& p) {
  const double vel[7] = {98, 98, 100, 130, 140, 180, 180};
  for (std::size_t i = 0; i < 7; ++i) {
    p.qd_max_rad_s[i] = vel[i] * kDeg;
    p.qdd_max_rad_s2[i] = 10.0;
  }
}

/// A monitoring message of COMMANDING_ACTIVE whose interpolator reports `ipo`.
MonitorMsg active(std::uint32_t seq, const Joints& ipo, Quality q = Quality::kExcellent) {
  return make_monitor(seq, Session::kCommandingActive, q, ipo);
}

class FriClientTest : public ::testing::Test {
 protected:
  void start(const std::function<void(FriClientParams&)>& tweak = nullptr) {
    FriClientParams p = test_params(ctl.port());
    if (tweak) tweak(p);
    client = std::make_unique<FriClient>(p, clock);
    client->configure();
    client->activate();
    ctl.connect(client->local_endpoint().port);
  }
  /// A loop that commands `q` in answer to every state.
  static ScriptedController::Loop command(const Joints& q) {
    return [q](const hal::ArmState& s) { return hal::ArmCommand{s.seq, to_vec(q)}; };
  }
  static ScriptedController::Check position_is(const Joints& q) {
    return [q](const CommandMsg& c) {
      ASSERT_TRUE(c.has_joint_position);
      for (std::size_t i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(c.q[i], q[i]) << "joint " << i;
    };
  }
  static void no_position(const CommandMsg& c) { EXPECT_FALSE(c.has_joint_position); }

  JumpClock clock;
  ScriptedController ctl;
  std::unique_ptr<FriClient> client;
};

const Joints kTarget = offset(kHome, 0.01);

TEST_F(FriClientTest, DefaultsFollowDrakeIiwaDriver) {
  const FriClientParams p;
  EXPECT_EQ(p.local_port, 30200);
  EXPECT_DOUBLE_EQ(p.startup_guard_s, 0.25);
  EXPECT_DOUBLE_EQ(p.clamp_margin_rad, 1.0 * kDeg);
  EXPECT_DOUBLE_EQ(p.command_expiry_s, 0.05);
  EXPECT_EQ(p.tau_external_trip_Nm, (Joints{60, 60, 60, 30, 12, 12, 6}));
}

TEST_F(FriClientTest, EchoesSequenceCounterInEveryAnswer) {
  start();
  for (std::uint32_t s = 10; s < 15; ++s) {
    ctl.expect("ready " + std::to_string(s), make_monitor(s, Session::kMonitoringReady), nullptr,
               [s](const CommandMsg& c) {
                 EXPECT_EQ(c.reflected_seq, s);
                 EXPECT_EQ(c.seq, s - 10);  // the client's own counter from 0
               });
  }
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().answers, 5u);
  EXPECT_EQ(client->counters().missed, 0u);
}

TEST_F(FriClientTest, DropsTheBacklogQueuedBeforeActivation) {
  // The controller sends from the moment it starts; what queued while the juggler set up is old
  // (and once the socket buffer is full the kernel drops the newest). activate() discards it, so
  // the first state answered is one that arrived after activation.
  client = std::make_unique<FriClient>(test_params(ctl.port()), clock);
  client->configure();
  ctl.connect(client->local_endpoint().port);
  for (std::uint32_t s = 1; s <= 5; ++s) ctl.send(make_monitor(s, Session::kMonitoringReady));
  std::this_thread::sleep_for(std::chrono::milliseconds(10));  // loopback delivery
  client->activate();
  EXPECT_EQ(client->counters().discarded_at_activation, 5u);
  ctl.expect("first after activation", make_monitor(6, Session::kMonitoringReady), nullptr,
             [](const CommandMsg& c) { EXPECT_EQ(c.reflected_seq, 6u); });
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().received, 1u);
  EXPECT_EQ(client->counters().stale, 0u);
}

TEST_F(FriClientTest, SendsHeaderOnlyWhileMonitoringAndNothingInIdle) {
  start();
  ctl.expect_silence("idle", make_monitor(1, Session::kIdle), command(kTarget));
  ctl.expect("monitoring wait", make_monitor(2, Session::kMonitoringWait), command(kTarget),
             no_position);
  ctl.expect("monitoring ready", make_monitor(3, Session::kMonitoringReady), command(kTarget),
             no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_send, hal::Status::kOk);
}

TEST_F(FriClientTest, AnswersInterpolatorPositionInCommandingWait) {
  start();
  const Joints ipo = offset(kHome, -0.2);
  ctl.expect("commanding wait", make_monitor(1, Session::kCommandingWait, Quality::kGood, ipo),
             command(kTarget), position_is(ipo));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.session, hal::SessionState::kCommandingWait);
}

TEST_F(FriClientTest, AppliesCommandsOnlyInCommandingActive) {
  start();
  ctl.expect("ready", make_monitor(1, Session::kMonitoringReady), command(kTarget), no_position);
  ctl.expect("wait", make_monitor(2, Session::kCommandingWait), command(kTarget),
             position_is(kHome));
  ctl.expect("active", make_monitor(3, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.session, hal::SessionState::kCommandingActive);
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kNormal);
}

TEST_F(FriClientTest, ReportsTheControllersOperationMode) {
  // T1, T2, AUT as the controller sends them (field 6 of robotInfo), unknown when it sends none.
  start();
  std::uint32_t seq = 1;
  for (const auto& [wire, mode] :
       {std::pair{OperationMode::kT1, hal::OperationMode::kT1},
        std::pair{OperationMode::kT2, hal::OperationMode::kT2},
        std::pair{OperationMode::kAutomatic, hal::OperationMode::kAutomatic}}) {
    MonitorMsg m = make_monitor(seq++, Session::kMonitoringReady);
    m.operation_mode = wire;
    ctl.expect("reported", m, command(kTarget), no_position);
    ctl.run(*client, clock);
    EXPECT_EQ(ctl.last_state.operation_mode, mode) << hal::to_string(mode);
  }
  MonitorMsg none = make_monitor(seq, Session::kMonitoringReady);
  none.has_operation_mode = false;
  ctl.expect("not reported", none, command(kTarget), no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.operation_mode, hal::OperationMode::kUnknown);
}

TEST_F(FriClientTest, HoldsInterpolatorPositionDuringStartupGuard) {
  start([](FriClientParams& p) { p.startup_guard_s = 2.0; });
  ctl.expect("first entry", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kHome));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.session, hal::SessionState::kCommandingWait) << "guard reports WAIT";
  clock.jump(2.5);
  ctl.expect("after the guard", make_monitor(2, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.session, hal::SessionState::kCommandingActive);
  EXPECT_EQ(client->counters().guard_holds, 1u);
}

TEST_F(FriClientTest, RefusesACommandBeyondTheBandAndBrakesInstead) {
  // The client no longer clamps: a command outside [limit - clamp margin] fails the wire monitor's
  // position rule, the braking step from the robot's history goes out instead (here the robot is
  // at rest, so it holds), and wire_violation latches.
  start();
  Joints wild = kHome;
  wild[0] = 3.5;  // beyond +170 deg
  ctl.expect("active", active(1, kHome), command(wild), position_is(kHome));
  ctl.expect("latched: brakes", active(2, kHome), command(kTarget), position_is(kHome));
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kWireViolation));
  EXPECT_EQ(client->wire_counters().position, 1u);
  EXPECT_EQ(client->wire_counters().violations, 1u);
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kSafetyStop);
}

TEST_F(FriClientTest, AJointLeftBeyondTheBandReturnsWithinTheLimitsNeverPulledBack) {
  // The review's case: a robot standing at 169.7 deg (the band ends at 169) was pulled back to
  // 169 in one period by the old clamp (12.2 mrad in 2 ms). Now a command further out is refused,
  // one that returns within the limits goes out as it is.
  start(iiwa_limits);
  Joints at = kHome;
  at[0] = 169.7 * kDeg;
  Joints back = at;
  back[0] -= 0.5 * 10.0 * 0.005 * 0.005;  // starting back at 10 rad/s^2 from rest
  ctl.expect("returning", active(1, at), command(back), position_is(back));
  ctl.run(*client, clock);
  EXPECT_FALSE(client->fault_latched(ClientFault::kWireViolation));
  EXPECT_EQ(client->wire_counters().violations, 0u);
  Joints out = at;
  out[0] += 1e-6;
  ctl.expect("further out", active(2, back), command(out), [&](const CommandMsg& c) {
    EXPECT_LE(c.q[0], back[0] + 1e-12) << "never further out";
  });
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kWireViolation));
  EXPECT_EQ(client->wire_counters().position, 1u);
}

TEST_F(FriClientTest, ReportsWhatTheRobotDidAsTheLastTwoPeriods) {
  start();
  const Joints a = kHome, b = offset(kHome, 0.001), c = offset(kHome, 0.002);
  ctl.expect("first", active(1, a), command(b), position_is(b));
  ctl.expect("applied", active(2, b), command(c), position_is(c));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.q_commanded_rad.eig(), to_vec(b).eig());
  EXPECT_EQ(ctl.last_state.q_commanded_prev_rad.eig(), to_vec(a).eig()) << "it moved a -> b";
  ctl.expect("held: c was not applied", active(3, b), command(c), position_is(c));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.q_commanded_rad.eig(), to_vec(b).eig());
  EXPECT_EQ(ctl.last_state.q_commanded_prev_rad.eig(), to_vec(b).eig()) << "a held period: at rest";
  EXPECT_EQ(client->counters().robot_held, 1u);
  ctl.expect("after a lost message", active(5, c), command(c), position_is(c));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_state.q_commanded_prev_rad.eig(), to_vec(c).eig())
      << "message 4 never came, so no answer to it: the robot held in period 5";
  EXPECT_EQ(client->counters().robot_held, 2u);
}

TEST_F(FriClientTest, EveryClientHoldBrakesWithinTheAccelerationLimitNeverAnInstantStop) {
  // The robot moves A1 at 0.41 rad/s (the review's speed) when a client hold begins: a latched
  // fault (quality FAIR), the robot's safety stop, an expired command, the start-up guard does not
  // apply (it was over). Each answer is the braking step: the velocity drops by a_max T per period.
  for (int kind = 0; kind < 3; ++kind) {
    SCOPED_TRACE(kind);
    ScriptedController c2;
    FriClientParams p = test_params(c2.port());
    iiwa_limits(p);
    p.command_expiry_s = 1.0;
    FriClient cl(p, clock);
    cl.configure();
    cl.activate();
    c2.connect(cl.local_endpoint().port);
    const double T = 0.005, v = 0.41, a = 10.0;
    Joints q0 = kHome, q1 = kHome;
    q1[0] += v * T;
    Joints q2 = q1;
    q2[0] += v * T;
    c2.expect("moving", active(1, q0), command(q1), nullptr);
    c2.expect("moving", active(2, q1), command(q2), nullptr);
    MonitorMsg m3 = active(3, q2, kind == 0 ? Quality::kFair : Quality::kExcellent);
    if (kind == 1) m3.safety = Safety::kStopLevel1;
    Joints q3 = q2;
    q3[0] += v * T;
    const auto loop = [&](const hal::ArmState& s) {
      if (kind == 2) clock.jump(1.5);
      return hal::ArmCommand{s.seq, to_vec(q3)};
    };
    c2.expect("the hold", m3, loop, [&](const CommandMsg& cm) {
      const double v_next = (cm.q[0] - q2[0]) / T;
      EXPECT_NEAR(v_next, v - a * T, 1e-9) << "braked by a_max T, not stopped";
    });
    c2.run(cl, clock);
  }
}

TEST_F(FriClientTest, EntersHoldWhenCommandsExpire) {
  start([](FriClientParams& p) { p.command_expiry_s = 1.0; });
  const Joints later = offset(kHome, 0.02);
  ctl.expect("fresh", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect(
      "expired: the loop answers 1.5 s after the state",
      make_monitor(2, Session::kCommandingActive, Quality::kExcellent, kTarget),
      [&](const hal::ArmState& s) {
        clock.jump(1.5);
        return hal::ArmCommand{s.seq, to_vec(later)};
      },
      position_is(kTarget));
  ctl.expect("fresh again",
             make_monitor(3, Session::kCommandingActive, Quality::kExcellent, kTarget),
             command(later), position_is(later));
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().expired_holds, 1u);
  EXPECT_EQ(client->counters().late, 1u);
}

TEST_F(FriClientTest, DoesNotMoveAfterReentryUntilRearmed) {
  start();
  const Joints reentry_ipo = offset(kHome, 0.05);
  const Joints moved = offset(kHome, 0.06);
  ctl.expect("active", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect("dropped out", make_monitor(2, Session::kMonitoringReady), command(kTarget),
             no_position);
  ctl.expect("re-entered", make_monitor(3, Session::kCommandingActive, Quality::kGood, reentry_ipo),
             command(moved), position_is(reentry_ipo));
  ctl.expect("still inhibited",
             make_monitor(4, Session::kCommandingActive, Quality::kGood, reentry_ipo),
             command(moved), position_is(reentry_ipo));
  ctl.run(*client, clock);
  EXPECT_TRUE(client->inhibited());
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kSafetyStop);
  EXPECT_EQ(client->counters().faults[static_cast<std::size_t>(ClientFault::kSessionLost)], 1u);
  EXPECT_EQ(client->counters().inhibit_holds, 2u);

  ctl.expect(
      "re-armed on purpose",
      make_monitor(5, Session::kCommandingActive, Quality::kGood, reentry_ipo),
      [&](const hal::ArmState& s) {
        client->rearm();
        return hal::ArmCommand{s.seq, to_vec(moved)};
      },
      position_is(moved));
  ctl.expect("normal again", make_monitor(6, Session::kCommandingActive, Quality::kGood, moved),
             command(moved), position_is(moved));
  ctl.run(*client, clock);
  EXPECT_FALSE(client->inhibited());
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kNormal);
}

TEST_F(FriClientTest, TripsOnExternalTorqueAndHolds) {
  start();
  MonitorMsg bump = active(2, kTarget);
  bump.tau_external[5] = -12.5;  // A6 trips at 12 N m
  MonitorMsg calm = active(3, kTarget);
  calm.tau_external[5] = 11.0;
  ctl.expect("normal", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect("bump", bump, command(offset(kHome, 0.03)), position_is(kTarget));
  ctl.expect("calm but latched", calm, command(offset(kHome, 0.03)), position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kExternalTorque));
  EXPECT_EQ(client->counters().faults[static_cast<std::size_t>(ClientFault::kExternalTorque)], 1u);
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kSafetyStop);
  MonitorMsg calm2 = calm;
  calm2.seq = 4;
  ctl.expect(
      "rearmed", calm2,
      [&](const hal::ArmState& s) {
        client->rearm();
        return hal::ArmCommand{s.seq, to_vec(offset(kHome, 0.011))};
      },
      position_is(offset(kHome, 0.011)));
  ctl.run(*client, clock);
  EXPECT_FALSE(client->fault_latched(ClientFault::kExternalTorque));
}

TEST_F(FriClientTest, QualityBelowGoodWhileCommandingIsAFault) {
  start();
  ctl.expect("excellent", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect("fair", active(2, kTarget, Quality::kFair), command(offset(kHome, 0.02)),
             position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kQualityLow));
  EXPECT_EQ(ctl.last_state.quality, hal::ConnectionQuality::kFair);
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kSafetyStop);
}

TEST_F(FriClientTest, RobotSafetyStopWhileCommandingIsAFault) {
  start();
  MonitorMsg stop = active(2, kTarget);
  stop.safety = Safety::kStopLevel0;
  ctl.expect("normal", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect("stop 0", stop, command(offset(kHome, 0.02)), position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kRobotSafety));
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kEmergencyStop);
}

TEST_F(FriClientTest, RejectsWrongReflectedSeqAndNonFiniteCommandsWithABrakingStep) {
  start();
  ctl.expect("normal", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.expect(
      "wrong seq", active(2, kTarget),
      [](const hal::ArmState& s) {
        return hal::ArmCommand{s.seq + 1, to_vec(offset(kHome, 0.5))};
      },
      position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_send, hal::Status::kRejected);
  EXPECT_EQ(client->counters().wrong_reflected_seq, 1u);
  Joints nan = kTarget;
  nan[2] = std::numeric_limits<double>::quiet_NaN();
  ctl.expect("nan", active(3, kTarget), command(nan), position_is(kTarget));
  ctl.run(*client, clock);
  EXPECT_EQ(ctl.last_send, hal::Status::kRejected);
  EXPECT_TRUE(client->fault_latched(ClientFault::kNonFiniteCommand));
  // Nothing left to answer: a second send for the same state is refused and sends nothing.
  EXPECT_EQ(client->send(hal::ArmCommand{3, to_vec(kTarget)}), hal::Status::kRejected);
}

TEST_F(FriClientTest, DeactivatedClientBrakesFromTheRobotsHistory) {
  start();
  ctl.expect("active", make_monitor(1, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.run(*client, clock);
  client->deactivate();
  ctl.expect("deactivated", active(2, kTarget), command(kHome), position_is(kTarget));
  ctl.run(*client, clock);
}

TEST_F(FriClientTest, AcceptsOnlyTheConfiguredController) {
  start();
  UdpSocket intruder;
  intruder.open(make_endpoint("127.0.0.1", 0));
  const auto bytes = ctl.bytes_of(make_monitor(1, Session::kCommandingActive));
  ASSERT_EQ(intruder.send_to(bytes, client->local_endpoint()), UdpSocket::Io::kOk);
  hal::ArmState s{};
  EXPECT_EQ(client->await_state(s, clock.now() + 30'000'000), hal::Status::kTimeout);
  EXPECT_EQ(client->counters().rejected[Reject::kWrongSource], 1u);
  EXPECT_EQ(client->counters().delivered, 0u);
  ctl.expect("the controller", make_monitor(2, Session::kMonitoringReady), nullptr, no_position);
  ctl.run(*client, clock);
}

TEST_F(FriClientTest, DropsMalformedDatagramsAndCountsThemByReason) {
  start();
  const auto good = ctl.bytes_of(make_monitor(1, Session::kCommandingActive));
  auto truncated = good;
  truncated.resize(good.size() / 2);
  std::vector<std::uint8_t> oversized(1600, 0x08);
  MonitorMsg wrong_id_msg = make_monitor(1, Session::kCommandingActive);
  auto wrong_id = ctl.bytes_of(wrong_id_msg);
  ASSERT_EQ(wrong_id[2], 0x08);  // header { messageIdentifier varint ... }
  wrong_id[3] ^= 0x01;           // its lowest bits
  auto corrupt = good;
  corrupt[0] = 0x07;  // field 0 with the reserved wire type 7
  MonitorMsg six = make_monitor(1, Session::kCommandingActive);
  six.n_joints = 6;
  auto six_joints = ctl.bytes_of(six);
  for (const auto* b : {&truncated, &oversized, &wrong_id, &corrupt, &six_joints})
    ctl.send_bytes(*b);
  hal::ArmState s{};
  EXPECT_EQ(client->await_state(s, clock.now() + 30'000'000), hal::Status::kTimeout);
  const RejectCounters& r = client->counters().rejected;
  EXPECT_EQ(r[Reject::kTooLong], 1u);
  EXPECT_EQ(r[Reject::kWrongIdentifier], 1u);
  EXPECT_EQ(r[Reject::kWrongJointCount], 1u);
  EXPECT_EQ(r[Reject::kParseError], 2u) << "truncated and corrupt";
  EXPECT_EQ(r.total(), 5u);
  EXPECT_EQ(client->counters().delivered, 0u);
  ctl.expect("a good one", make_monitor(2, Session::kCommandingActive), command(kTarget),
             position_is(kTarget));
  ctl.run(*client, clock);
}

TEST_F(FriClientTest, KeepsNewestStateAndCountsStaleDuplicateReordered) {
  start();
  ctl.send(make_monitor(5, Session::kMonitoringReady));
  ctl.send(make_monitor(7, Session::kMonitoringReady));
  ctl.send(make_monitor(6, Session::kMonitoringReady));
  ctl.send(make_monitor(7, Session::kMonitoringReady));
  hal::ArmState s{};
  ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
  EXPECT_EQ(s.seq, 7u);
  EXPECT_EQ(client->counters().stale, 1u);
  EXPECT_EQ(client->counters().reordered, 1u);
  EXPECT_EQ(client->counters().duplicate, 1u);
  EXPECT_EQ(client->counters().missed, 1u) << "seq 5 is never answered";
  ASSERT_EQ(client->send(hal::ArmCommand{7, s.q_rad}), hal::Status::kOk);
  const auto a = ctl.receive(hal::kNanosPerSecond);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->reflected_seq, 7u);
  // Nothing newer: the next wait times out, however many duplicates of 7 arrive.
  ctl.send(make_monitor(7, Session::kMonitoringReady));
  EXPECT_EQ(client->await_state(s, clock.now() + 20'000'000), hal::Status::kTimeout);
  EXPECT_EQ(client->counters().duplicate, 2u);
}

TEST_F(FriClientTest, ReportsTheKernelReceiveTimeOfTheDeliveredState) {
  // The loop's wake-up latency (juggler-latency) is measured from this time: when the kernel
  // received the datagram, not when the loop came to read it. On loopback the kernel receives
  // within the sender's sendto. Each state is read 10 ms after it was sent, with a 50 ms period,
  // so that however late the sleep ends the stamp stays within the kMaxStampAgePeriods it may be
  // old before it is discarded as a clock step.
  // Linux turns receive stamping on for the whole system from a work queue, some time after the
  // first socket asks for it (net_enable_timestamp); until then a datagram is stamped when it is
  // read. So the first states may carry the read time; within a few tries one must not.
  start([](FriClientParams& p) { p.send_period_s = 0.05; });
  const auto at_50ms = [](std::uint32_t seq) {
    MonitorMsg m = make_monitor(seq, Session::kMonitoringReady);
    m.send_period_ms = 50;
    return m;
  };
  hal::ArmState s{};
  EXPECT_EQ(client->last_receive_ns(), 0);
  constexpr hal::Nanos kClockReadings = 1'000'000;  // realtime against monotonic, a loaded machine
  bool stamped = false;
  std::uint32_t seq = 0;
  for (int attempt = 0; attempt < 20 && !stamped; ++attempt) {
    const hal::Nanos before_send = clock.now();
    ctl.send(at_50ms(++seq));
    const hal::Nanos after_send = clock.now();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
    const hal::Nanos returned = clock.now();
    EXPECT_GE(client->last_receive_ns(), before_send - kClockReadings);
    stamped = returned - client->last_receive_ns() >= 9'000'000;
    if (stamped) {
      EXPECT_LE(client->last_receive_ns(), after_send + kClockReadings);
    }
    (void)client->send(hal::ArmCommand{s.seq, s.q_rad});
    (void)ctl.receive(hal::kNanosPerSecond);
  }
  EXPECT_TRUE(stamped) << "every state carried the time it was read, not when it arrived";
  EXPECT_EQ(client->discarded_stamps(), 0u);
  // A timeout leaves it; a newer state moves it on.
  const hal::Nanos last = client->last_receive_ns();
  EXPECT_EQ(client->await_state(s, clock.now() + 10'000'000), hal::Status::kTimeout);
  EXPECT_EQ(client->last_receive_ns(), last);
  ctl.send(at_50ms(++seq));
  ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
  EXPECT_GT(client->last_receive_ns(), last);
  EXPECT_FALSE(client->fault_latched(ClientFault::kPeriodMismatch));
  (void)client->send(hal::ArmCommand{s.seq, s.q_rad});
  (void)ctl.receive(hal::kNanosPerSecond);
}

TEST_F(FriClientTest, TimesOutAtTheDeadlineWithoutAState) {
  start();
  hal::ArmState s{};
  const hal::Nanos t0 = clock.now();
  EXPECT_EQ(client->await_state(s, t0 + 30'000'000), hal::Status::kTimeout);
  EXPECT_GE(clock.now() - t0, 30'000'000) << "returned before the deadline";
}

TEST_F(FriClientTest, CountsLateAnswersAndMeasuresRoundTrip) {
  start();
  ctl.expect("prompt", make_monitor(1, Session::kMonitoringReady), nullptr, no_position);
  ctl.expect(
      "late: 20 ms after a 5 ms period", make_monitor(2, Session::kMonitoringReady),
      [&](const hal::ArmState& s) {
        clock.jump(0.020);
        return hal::ArmCommand{s.seq, s.q_rad};
      },
      no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().late, 1u);
  EXPECT_EQ(client->round_trip().count(), 2u);
  EXPECT_GE(client->round_trip().max_ns(), 20'000'000);
  // One unanswered state followed by a newer one counts as missed.
  ctl.send(make_monitor(3, Session::kMonitoringReady));
  hal::ArmState s{};
  ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
  ctl.expect("after a missed answer", make_monitor(4, Session::kMonitoringReady), nullptr,
             no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().missed, 1u);
}

TEST_F(FriClientTest, MapsControllerTimeOntoTheHalClock) {
  start();
  ctl.expect("first", make_monitor(1, Session::kMonitoringReady), nullptr, no_position);
  ctl.run(*client, clock);
  const hal::ArmState first = ctl.last_state;
  const hal::Nanos after_first = clock.now();
  clock.jump(0.005);  // the robot stamps advance 5 ms per seq
  ctl.expect("second", make_monitor(2, Session::kMonitoringReady), nullptr, no_position);
  ctl.run(*client, clock);
  const hal::ArmState second = ctl.last_state;
  EXPECT_LE(first.stamp_ns, after_first);
  EXPECT_LE(second.stamp_ns, clock.now());
  // The mapped stamps follow the robot's 5 ms step, not the receive jitter (the offset only
  // ever moves down toward the fastest delivery).
  EXPECT_NEAR(static_cast<double>(second.stamp_ns - first.stamp_ns), 5e6, 5e3);
  EXPECT_TRUE(client->time_sync().valid());
}

TEST(FriClientConfig, RefusesEmptyLimitsAndBadAddresses) {
  testing::JumpClock clock;
  FriClientParams p = test_params(30999);
  p.q_max_rad[2] = p.q_min_rad[2];
  FriClient a(p, clock);
  EXPECT_THROW(a.configure(), std::runtime_error);
  p = test_params(30999);
  p.controller_address = "not-an-address";
  FriClient b(p, clock);
  EXPECT_THROW(b.configure(), std::exception);
  p = test_params(30999);
  p.qdd_max_rad_s2[3] = 0.0;
  FriClient c(p, clock);
  EXPECT_THROW(c.configure(), std::runtime_error);
}

TEST(FriClientConfig, RefusesControllerPortZeroAndPeriodsThatAreNotWholeMilliseconds) {
  testing::JumpClock clock;
  FriClientParams p = test_params(0);
  FriClient any_port(p, clock);
  try {
    any_port.configure();
    ADD_FAILURE() << "port 0 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("controller_port"), std::string::npos) << e.what();
  }
  for (const double period : {0.0015, 0.0005, 0.101}) {
    p = test_params(30999);
    p.send_period_s = period;
    FriClient c(p, clock);
    EXPECT_THROW(c.configure(), std::runtime_error) << period;
  }
}

TEST_F(FriClientTest, FollowsASequenceJumpOnlyAfterARunOfConsecutiveMessages) {
  // One datagram with the counter + 2^31 - 1 locked the genuine controller out (any forward jump
  // was accepted). Now it is counted and ignored; a new sequence is followed once 5 consecutive
  // messages confirm it (a controller restart).
  start();
  ctl.expect("genuine", make_monitor(10, Session::kMonitoringReady), nullptr, no_position);
  ctl.run(*client, clock);
  ctl.send(make_monitor(10u + 2147483647u, Session::kMonitoringReady));
  ctl.expect("genuine goes on", make_monitor(11, Session::kMonitoringReady), nullptr, no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().sequence_jumps, 1u);
  for (std::uint32_t s = 50000; s < 50004; ++s)
    ctl.send(make_monitor(s, Session::kMonitoringReady));
  ctl.expect("still the genuine", make_monitor(12, Session::kMonitoringReady), nullptr,
             no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().sequence_jumps, 5u);
  ctl.expect("the fifth of a run: followed", make_monitor(50004, Session::kMonitoringReady),
             nullptr, no_position);
  ctl.run(*client, clock);
  EXPECT_EQ(client->counters().resyncs, 1u);
}

TEST_F(FriClientTest, ASendPeriodMismatchRefusesCommandingAndFallsSilent) {
  start();  // configured for 5 ms
  MonitorMsg m = make_monitor(1, Session::kCommandingWait);
  m.send_period_ms = 1;
  ctl.expect_silence("a 1 ms controller", m, nullptr);
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kPeriodMismatch));
  EXPECT_EQ(ctl.last_state.safety, hal::SafetyState::kSafetyStop);
  EXPECT_GE(client->counters().silent, 1u);
  const auto lines = client->fault_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("1 ms"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("5 ms"), std::string::npos) << lines[0];
}

TEST_F(FriClientTest, APeriodMismatchIsAlsoSeenInTheTimeBetweenMessages) {
  // A controller whose sendPeriod field says 5 ms but that sends (and stamps) every 1 ms.
  start();
  MonitorMsg m;
  for (std::uint32_t s = 1; s <= FriClient::kPeriodWindow + 1; ++s) {
    m = make_monitor(s, Session::kMonitoringReady);
    const hal::Nanos t = 1'000'000'000 + static_cast<hal::Nanos>(s) * 1'000'000;
    m.stamp_sec = static_cast<std::uint32_t>(t / hal::kNanosPerSecond);
    m.stamp_nanosec = static_cast<std::uint32_t>(t % hal::kNanosPerSecond);
    ctl.send(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  hal::ArmState s{};
  ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
  EXPECT_TRUE(client->fault_latched(ClientFault::kPeriodMismatch));
  EXPECT_EQ(client->send(hal::ArmCommand{s.seq, s.q_commanded_rad}), hal::Status::kRejected);
  EXPECT_FALSE(ctl.receive(20'000'000).has_value()) << "silent";
}

TEST_F(FriClientTest, AnImplausibleInterpolatorPositionIsNeverEchoed) {
  // COMMANDING_WAIT echoed whatever interpolator position arrived: a reported +0.5 rad came back
  // as a 0.5 rad step. Now a position the joint cannot have reached is refused with a fault and
  // the client falls silent.
  start(iiwa_limits);
  ctl.expect("wait", make_monitor(1, Session::kCommandingWait), nullptr, position_is(kHome));
  ctl.expect_silence(
      "jumped 0.5 rad in one period",
      make_monitor(2, Session::kCommandingWait, Quality::kExcellent, offset(kHome, 0.5)), nullptr);
  ctl.expect_silence("and after", make_monitor(3, Session::kCommandingWait), nullptr);
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kImplausibleState));
  const auto lines = client->fault_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("A1"), std::string::npos) << lines[0];
}

TEST_F(FriClientTest, AnImplausibleReportSupersededBeforeTheLoopReadItStillFaults) {
  // Only the delivered (newest) message was judged: one implausible report followed by a
  // plausible one in the same drain (a late loop, a controller catching up) went unseen, and
  // fri_fault_implausible_state said 0 (a hostile-controller run in CI). Every message is judged.
  start(iiwa_limits);
  ctl.expect("active", make_monitor(1, Session::kCommandingActive), nullptr, position_is(kHome));
  ctl.run(*client, clock);
  ctl.send(make_monitor(2, Session::kCommandingActive, Quality::kExcellent, offset(kHome, 0.5)));
  ctl.send(make_monitor(3, Session::kCommandingActive));
  std::this_thread::sleep_for(std::chrono::milliseconds(10));  // both queued before the read
  hal::ArmState s{};
  ASSERT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
  EXPECT_EQ(s.seq, 3u) << "the newest is delivered";
  EXPECT_TRUE(client->fault_latched(ClientFault::kImplausibleState));
  EXPECT_EQ(client->counters().implausible, 2u) << "the jump there and the jump back";
  EXPECT_EQ(client->send(hal::ArmCommand{s.seq, s.q_commanded_rad}), hal::Status::kRejected);
  EXPECT_FALSE(ctl.receive(20'000'000).has_value()) << "silent";
}

TEST_F(FriClientTest, AnInterpolatorPositionBeyondTheLimitsIsNeverEchoed) {
  start(iiwa_limits);
  Joints beyond = kHome;
  beyond[1] = 121.0 * kDeg;  // A2's limit is 120 deg
  ctl.expect_silence(
      "beyond", make_monitor(1, Session::kCommandingWait, Quality::kExcellent, beyond), nullptr);
  ctl.run(*client, clock);
  EXPECT_TRUE(client->fault_latched(ClientFault::kImplausibleState));
  EXPECT_EQ(client->counters().implausible, 1u);
}

// Started before the robot side (issue 15, item 1): activate() waits connect_timeout_s for the
// controller's first valid monitoring message, which the loop's first await_state then delivers.
class FriClientConnect : public ::testing::Test {
 protected:
  /// A configured client of `ctl` that waits `timeout_s` in activate().
  std::unique_ptr<FriClient> configured(double timeout_s) {
    FriClientParams p = test_params(ctl.port());
    p.connect_timeout_s = timeout_s;
    auto c = std::make_unique<FriClient>(p, clock);
    c->configure();
    return c;
  }
  JumpClock clock;
  ScriptedController ctl;
};

TEST_F(FriClientConnect, ActivateWaitsForTheControllersFirstMessage) {
  const auto c = configured(5.0);
  FriClient& client = *c;
  ctl.connect(client.local_endpoint().port);
  std::thread robot([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ctl.send(make_monitor(7, Session::kMonitoringReady));
  });
  const auto t0 = std::chrono::steady_clock::now();
  client.activate();
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  robot.join();
  EXPECT_GE(waited, 0.15);
  hal::ArmState s{};
  ASSERT_EQ(client.await_state(s, clock.now()), hal::Status::kOk);  // already there: no wait
  EXPECT_EQ(s.seq, 7u);
  ASSERT_EQ(client.send(hal::ArmCommand{s.seq, s.q_commanded_rad}), hal::Status::kOk);
  EXPECT_TRUE(ctl.receive(2 * hal::kNanosPerSecond).has_value());
}

std::string activate_error(FriClient& client) {
  try {
    client.activate();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST_F(FriClientConnect, TimeoutNamesWhatArrivedInstead) {
  {
    const auto silent = configured(0.3);
    const std::string e = activate_error(*silent);
    EXPECT_NE(e.find("no monitoring message from the controller at 127.0.0.1:" +
                     std::to_string(ctl.port()) + " in 0.3 s on 127.0.0.1:"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("arrived instead: nothing"), std::string::npos) << e;
  }
  {
    // A robot that sends from another port (the configured controller_port is wrong) and one
    // garbage datagram from the right one.
    const auto c = configured(0.3);
    FriClient& client = *c;
    const Endpoint to_client = client.local_endpoint();
    UdpSocket other;
    other.open(make_endpoint("127.0.0.1", 0));
    std::array<std::uint8_t, kMaxDatagramBytes> buf{};
    const EncodeResult r = encode_monitor(make_monitor(1, Session::kMonitoringReady), buf);
    ASSERT_EQ(r.status, EncodeStatus::kOk);
    ctl.connect(to_client.port);
    std::thread robot([&] {  // during the wait (what queued before activate() is discarded)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      for (int i = 0; i < 3; ++i) {
        (void)other.send_to(std::span<const std::uint8_t>(buf.data(), r.size), to_client);
      }
      ctl.send_bytes({0xff, 0xff, 0xff});
    });
    const std::string e = activate_error(client);
    robot.join();
    EXPECT_NE(e.find("3 datagrams from 127.0.0.1:" + std::to_string(other.local().port) +
                     " (not the configured controller address and port)"),
              std::string::npos)
        << e;
    EXPECT_NE(e.find("1 datagram from the controller rejected: "), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace juggler::fri
