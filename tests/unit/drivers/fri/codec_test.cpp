// FRI codec against messages built byte by byte from the field table.
#include "juggler/fri/codec.hpp"
#include "juggler/fri/send_period.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "wire_writer.hpp"

namespace juggler::fri {
namespace {

using testing::Wire;

TEST(SendPeriod, SecondsAreWholeMillisecondsOnTheHalClockOrZero) {
  EXPECT_EQ(send_period_ns(0.001), 1'000'000);
  EXPECT_EQ(send_period_ns(0.005), 5'000'000);
  EXPECT_EQ(send_period_ns(0.1), 100'000'000);
  EXPECT_EQ(send_period_ns(0.0015), 0);  // not whole milliseconds
  EXPECT_EQ(send_period_ns(0.0005), 0);  // below 1 ms
  EXPECT_EQ(send_period_ns(0.2), 0);     // above 100 ms
  EXPECT_EQ(send_period_ns(std::nan("")), 0);
}

TEST(SendPeriod, TheWiresMillisecondsConvertBothWays) {
  EXPECT_EQ(wire_period_ns(2), 2'000'000);
  EXPECT_EQ(wire_period_ms(2'000'000), 2u);
  EXPECT_EQ(wire_period_ms(send_period_ns(0.01)), 10u);
}

const std::vector<double> kQ = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};

struct MonitorParts {
  std::uint32_t id = kMonitorMessageId;
  std::vector<double> q = kQ;
  bool packed = false;
  bool header = true;
  bool connection = true;
  std::uint64_t session = 4;
  std::int64_t n_joints = 7;
  std::vector<double> ipo = kQ;
  std::vector<double> ext = {0, 0, 0, 0, 0, 0, 0};
};

// FRIMonitoringMessage: 1 header, 2 robotInfo, 3 monitorData, 4 connectionInfo, 5 ipoData.
std::vector<std::uint8_t> monitor_bytes(const MonitorParts& p) {
  Wire robot;
  robot.u(1, static_cast<std::uint64_t>(p.n_joints)).u(2, 0).u(6, 2).u(7, 0);
  for (int i = 0; i < 7; ++i) robot.u(5, 2);
  Wire stamp;
  stamp.u(1, 12).u(2, 345'000'000);
  Wire monitor;
  monitor.msg(1, Wire::joints(p.q, p.packed))
      .msg(2, Wire::joints(kQ, p.packed))
      .msg(3, Wire::joints(kQ, p.packed))
      .msg(5, Wire::joints(p.ext, p.packed))
      .msg(15, stamp);
  Wire conn;
  conn.u(1, p.session).u(2, 3).u(3, 2).u(4, 1);
  Wire ipo;
  ipo.msg(1, Wire::joints(p.ipo, p.packed)).u(10, 1).u(11, 1).d(12, 1.0);
  Wire m;
  if (p.header) m.msg(1, Wire::header(p.id, 41, 40));
  m.msg(2, robot).msg(3, monitor);
  if (p.connection) m.msg(4, conn);
  m.msg(5, ipo);
  return m.bytes;
}

Reject decode(const std::vector<std::uint8_t>& b, MonitorMsg& m) {
  return decode_monitor(std::span<const std::uint8_t>(b.data(), b.size()), m);
}

TEST(FriCodec, DecodesUnpackedMonitoringMessageFromFieldTable) {
  MonitorMsg m;
  ASSERT_EQ(decode(monitor_bytes({}), m), Reject::kNone);
  EXPECT_EQ(m.seq, 41u);
  EXPECT_EQ(m.reflected_seq, 40u);
  EXPECT_EQ(m.session, Session::kCommandingActive);
  EXPECT_EQ(m.quality, Quality::kExcellent);
  EXPECT_EQ(m.send_period_ms, 2u);
  EXPECT_EQ(m.receive_multiplier, 1u);
  EXPECT_EQ(m.operation_mode, OperationMode::kAutomatic);
  EXPECT_EQ(m.n_drive_states, 7);
  EXPECT_EQ(m.drive_state[6], DriveState::kActive);
  EXPECT_TRUE(m.has_stamp);
  EXPECT_EQ(m.stamp_sec, 12u);
  EXPECT_EQ(m.stamp_nanosec, 345'000'000u);
  EXPECT_TRUE(m.has_ipo_q);
  EXPECT_EQ(m.client_command_mode, ClientCommandMode::kPosition);
  EXPECT_EQ(m.overlay_type, OverlayType::kJoint);
  EXPECT_DOUBLE_EQ(m.tracking_performance, 1.0);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_DOUBLE_EQ(m.q_measured[i], kQ[i]);
    EXPECT_DOUBLE_EQ(m.ipo_q[i], kQ[i]);
  }
}

TEST(FriCodec, DecodesPackedJointValuesToo) {
  MonitorParts p;
  p.packed = true;
  MonitorMsg m;
  ASSERT_EQ(decode(monitor_bytes(p), m), Reject::kNone);
  for (std::size_t i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(m.q_measured[i], kQ[i]);
  EXPECT_TRUE(m.has_tau_external);
}

TEST(FriCodec, EncodesCommandJointValuesUnpackedLikeKukasClient) {
  CommandMsg c;
  c.seq = 5;
  c.reflected_seq = 41;
  c.has_joint_position = true;
  for (std::size_t i = 0; i < 7; ++i) c.q[i] = kQ[i];
  std::array<std::uint8_t, kMaxDatagramBytes> buf{};
  const EncodeResult r = encode_command(c, buf);
  ASSERT_EQ(r.status, EncodeStatus::kOk);

  Wire data;
  data.msg(1, Wire::joints(kQ, /*packed=*/false));
  Wire expected;
  expected.msg(1, Wire::header(kCommandMessageId, 5, 41)).msg(2, data);
  ASSERT_EQ(r.size, expected.bytes.size());
  EXPECT_EQ(std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(r.size)),
            expected.bytes);
}

TEST(FriCodec, MonitorRoundTripsThroughOurEncoder) {
  MonitorMsg in;
  in.seq = 7;
  in.reflected_seq = 6;
  in.has_robot_info = true;
  in.has_safety = true;
  in.safety = Safety::kStopLevel1;
  in.n_drive_states = 7;
  in.session = Session::kCommandingWait;
  in.quality = Quality::kGood;
  in.has_send_period = true;
  in.send_period_ms = 1;
  for (std::size_t i = 0; i < 7; ++i) {
    in.q_measured[i] = 0.01 * static_cast<double>(i);
    in.ipo_q[i] = -0.02 * static_cast<double>(i);
    in.tau_external[i] = 1.5;
  }
  in.has_tau_external = true;
  in.has_ipo = in.has_ipo_q = true;
  in.has_stamp = true;
  in.stamp_sec = 3;
  in.stamp_nanosec = 4;
  std::array<std::uint8_t, kMaxDatagramBytes> buf{};
  const EncodeResult r = encode_monitor(in, buf);
  ASSERT_EQ(r.status, EncodeStatus::kOk);
  EXPECT_LT(r.size, 600u);
  // Unpacked on the wire: the first joint value inside measuredJointPosition has tag 0x09.
  MonitorMsg out;
  ASSERT_EQ(decode_monitor(std::span<const std::uint8_t>(buf.data(), r.size), out), Reject::kNone);
  EXPECT_EQ(out.seq, 7u);
  EXPECT_EQ(out.safety, Safety::kStopLevel1);
  EXPECT_EQ(out.session, Session::kCommandingWait);
  EXPECT_EQ(out.quality, Quality::kGood);
  EXPECT_EQ(out.q_measured, in.q_measured);
  EXPECT_EQ(out.ipo_q, in.ipo_q);
  EXPECT_EQ(out.tau_external, in.tau_external);
  EXPECT_FALSE(out.has_tau_measured);
  EXPECT_EQ(out.stamp_nanosec, 4u);
}

TEST(FriCodec, CommandRoundTrips) {
  CommandMsg in;
  in.seq = 1;
  in.reflected_seq = 2;
  in.has_joint_position = true;
  in.q = {1, 2, 3, 4, 5, 6, 7};
  std::array<std::uint8_t, 200> buf{};
  const EncodeResult r = encode_command(in, buf);
  ASSERT_EQ(r.status, EncodeStatus::kOk);
  CommandMsg out;
  ASSERT_EQ(decode_command(std::span<const std::uint8_t>(buf.data(), r.size), out), Reject::kNone);
  EXPECT_EQ(out.reflected_seq, 2u);
  EXPECT_TRUE(out.has_joint_position);
  EXPECT_EQ(out.q, in.q);
}

TEST(FriCodec, EncoderRefusesNonFiniteAndSmallBuffers) {
  CommandMsg c;
  c.has_joint_position = true;
  c.q[3] = std::numeric_limits<double>::quiet_NaN();
  std::array<std::uint8_t, 200> buf{};
  EXPECT_EQ(encode_command(c, buf).status, EncodeStatus::kNonFinite);
  c.q[3] = 0.0;
  std::array<std::uint8_t, 10> tiny{};
  EXPECT_EQ(encode_command(c, tiny).status, EncodeStatus::kBufferTooSmall);
}

// ---- every reject reason ----

TEST(FriCodec, RejectsEmptyAndOversize) {
  MonitorMsg m;
  EXPECT_EQ(decode({}, m), Reject::kTooShort);
  std::vector<std::uint8_t> big = monitor_bytes({});
  big.resize(kMaxDatagramBytes + 1, 0);
  EXPECT_EQ(decode(big, m), Reject::kTooLong);
}

TEST(FriCodec, RejectsWrongIdentifier) {
  MonitorParts p;
  p.id = kCommandMessageId;
  MonitorMsg m;
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kWrongIdentifier);
}

TEST(FriCodec, RejectsMissingRequiredFields) {
  MonitorMsg m;
  MonitorParts p;
  p.header = false;  // schema-required
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kMissingField);
  p = {};
  p.connection = false;  // we need the session state
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kMissingField);
  // A header without its required reflectedSequenceCounter.
  Wire h;
  h.u(1, kMonitorMessageId).u(2, 1);
  Wire conn;
  conn.u(1, 1).u(2, 1);
  Wire mon;
  mon.msg(1, Wire::joints(kQ, false));
  Wire w;
  w.msg(1, h).msg(3, mon).msg(4, conn);
  EXPECT_EQ(decode(w.bytes, m), Reject::kMissingField);
}

TEST(FriCodec, RejectsWrongJointCount) {
  MonitorMsg m;
  MonitorParts p;
  p.q = {0, 0, 0, 0, 0, 0};  // 6
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kWrongJointCount);
  p.q = std::vector<double>(13, 0.0);  // more than any storage
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kWrongJointCount);
  p = {};
  p.ipo = std::vector<double>(8, 0.0);
  p.packed = true;
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kWrongJointCount);
  p = {};
  p.n_joints = 6;  // robotInfo.numberOfJoints
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kWrongJointCount);
}

TEST(FriCodec, RejectsNonFiniteValues) {
  MonitorMsg m;
  MonitorParts p;
  p.q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kNonFinite);
  p = {};
  p.ext[6] = -std::numeric_limits<double>::infinity();
  p.packed = true;
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kNonFinite);
}

TEST(FriCodec, RejectsUnknownEnumValues) {
  MonitorParts p;
  p.session = 9;
  MonitorMsg m;
  EXPECT_EQ(decode(monitor_bytes(p), m), Reject::kBadEnum);
}

TEST(FriCodec, RejectsOverlongStringsAndListsAsFieldOverflow) {
  MonitorMsg m;
  auto with_io = [](int count, std::size_t name_len) {
    std::vector<std::uint8_t> b = monitor_bytes({});
    // monitorData is field 3 and merges: append a second monitorData with the IO values.
    Wire mon;
    for (int i = 0; i < count; ++i) {
      Wire io;
      io.str(1, std::string(name_len, 'a')).u(2, 1).u(3, 0).u(4, 1);
      mon.msg(8, io);
    }
    Wire extra;
    extra.msg(3, mon);
    b.insert(b.end(), extra.bytes.begin(), extra.bytes.end());
    return b;
  };
  EXPECT_EQ(decode(with_io(10, 63), m), Reject::kNone);
  EXPECT_EQ(decode(with_io(1, 64), m), Reject::kFieldOverflow);
  EXPECT_EQ(decode(with_io(11, 5), m), Reject::kFieldOverflow);
}

TEST(FriCodec, RejectsTruncatedAndCorruptBytesAsParseErrors) {
  MonitorMsg m;
  std::vector<std::uint8_t> b = monitor_bytes({});
  std::vector<std::uint8_t> cut(b.begin(), b.begin() + static_cast<long>(b.size() / 2));
  EXPECT_EQ(decode(cut, m), Reject::kParseError);
  // A joint value with the varint wire type instead of 64-bit.
  Wire bad_jv;
  bad_jv.u(1, 5);
  Wire mon;
  mon.msg(1, bad_jv);
  Wire conn;
  conn.u(1, 1).u(2, 1);
  Wire w;
  w.msg(1, Wire::header(kMonitorMessageId, 1, 0)).msg(3, mon).msg(4, conn);
  EXPECT_EQ(decode(w.bytes, m), Reject::kParseError);
  // A length prefix past the end of the buffer.
  std::vector<std::uint8_t> lie = {0x0A, 0x7F, 0x08, 0x01};
  EXPECT_EQ(decode(lie, m), Reject::kParseError);
}

TEST(FriCodec, CommandDecoderChecksIdentifierJointsAndFiniteness) {
  auto cmd = [](std::uint32_t id, const std::vector<double>& q, bool packed) {
    Wire data;
    data.msg(1, Wire::joints(q, packed));
    Wire w;
    w.msg(1, Wire::header(id, 3, 9)).msg(2, data);
    return w.bytes;
  };
  CommandMsg c;
  auto dec = [&](const std::vector<std::uint8_t>& b) {
    return decode_command(std::span<const std::uint8_t>(b.data(), b.size()), c);
  };
  EXPECT_EQ(dec(cmd(kCommandMessageId, kQ, false)), Reject::kNone);
  EXPECT_EQ(c.reflected_seq, 9u);
  EXPECT_DOUBLE_EQ(c.q[6], 0.7);
  EXPECT_EQ(dec(cmd(kCommandMessageId, kQ, true)), Reject::kNone);
  EXPECT_DOUBLE_EQ(c.q[6], 0.7);
  EXPECT_EQ(dec(cmd(kMonitorMessageId, kQ, false)), Reject::kWrongIdentifier);
  EXPECT_EQ(dec(cmd(kCommandMessageId, {1, 2, 3}, false)), Reject::kWrongJointCount);
  EXPECT_EQ(dec(cmd(kCommandMessageId, {1, 2, 3, 4, 5, 6, NAN}, false)), Reject::kNonFinite);
  EXPECT_EQ(dec({}), Reject::kTooShort);
  // A header-only command (what a client sends while monitoring) is valid.
  Wire w;
  w.msg(1, Wire::header(kCommandMessageId, 0, 1));
  EXPECT_EQ(dec(w.bytes), Reject::kNone);
  EXPECT_FALSE(c.has_joint_position);
}

TEST(FriCodec, UnknownFieldsAreSkipped) {
  std::vector<std::uint8_t> b = monitor_bytes({});
  Wire extra;
  extra.u(99, 5).str(100, "future");
  b.insert(b.end(), extra.bytes.begin(), extra.bytes.end());
  MonitorMsg m;
  EXPECT_EQ(decode(b, m), Reject::kNone);
}

TEST(FriCodec, EveryRejectReasonHasAName) {
  for (std::size_t i = 0; i < kRejectCount; ++i) {
    EXPECT_STRNE(to_string(static_cast<Reject>(i)), "unknown") << i;
  }
  RejectCounters c;
  c.count(Reject::kParseError);
  c.count(Reject::kParseError);
  c.count(Reject::kWrongSource);
  EXPECT_EQ(c[Reject::kParseError], 2u);
  EXPECT_EQ(c.total(), 3u);
}

}  // namespace
}  // namespace juggler::fri
