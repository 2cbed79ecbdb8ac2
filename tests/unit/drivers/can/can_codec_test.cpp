// The CAN ball protocol without a socket (this machine's kernel has no AF_CAN; the socket, the
// source and the publisher are tested in the VM: tests/vm/). Frames are built byte by byte here
// from the layout in docs/protocol.md, not only through the encoder.
#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "juggler/can/assembler.hpp"
#include "juggler/can/codec.hpp"
#include "juggler/can/error_frames.hpp"
#include "juggler/can/receive_age.hpp"
#include "juggler/core/alloc_guard.hpp"

namespace juggler::can {
namespace {

constexpr Nanos kMs = 1'000'000;

// A frame from the layout by hand: the CRC computed bit by bit here, independent of the encoder.
std::uint8_t reference_crc(std::uint32_t id, const std::array<std::uint8_t, 8>& d) {
  std::uint8_t bytes[9] = {static_cast<std::uint8_t>(id & 0xFF),
                           static_cast<std::uint8_t>(id >> 8),
                           d[1],
                           d[2],
                           d[3],
                           d[4],
                           d[5],
                           d[6],
                           d[7]};
  unsigned crc = 0xFF;
  for (std::uint8_t b : bytes) {
    for (int i = 7; i >= 0; --i) {
      const unsigned top = ((crc >> 7) ^ (static_cast<unsigned>(b) >> i)) & 1u;
      crc = ((crc << 1) & 0xFF) ^ (top ? 0x1D : 0);
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::uint8_t lo(std::uint16_t v) { return static_cast<std::uint8_t>(v & 0xFF); }
std::uint8_t hi(std::uint16_t v) { return static_cast<std::uint8_t>(v >> 8); }

/// An 8-byte frame `id`: the CRC, `counter`, then bytes 2..7 of the payload.
Frame crc_frame(std::uint32_t id, std::uint8_t counter, std::array<std::uint8_t, 6> rest) {
  Frame f;
  f.id = id;
  f.dlc = 8;
  f.data[1] = counter;
  for (std::size_t i = 0; i < rest.size(); ++i) f.data[2 + i] = rest[i];
  f.data[0] = reference_crc(f.id, f.data);
  return f;
}

Frame pos_frame(std::uint32_t tracker, std::uint8_t counter, std::int16_t x, std::int16_t y,
                std::int16_t z) {
  const auto u = [](std::int16_t v) { return static_cast<std::uint16_t>(v); };
  return crc_frame(0x300 + 2 * tracker, counter,
                   {lo(u(x)), hi(u(x)), lo(u(y)), hi(u(y)), lo(u(z)), hi(u(z))});
}

Frame status_frame(std::uint32_t tracker, std::uint8_t counter, std::uint16_t age,
                   std::uint16_t sigma, std::uint8_t quality) {
  return crc_frame(0x301 + 2 * tracker, counter,
                   {lo(age), hi(age), lo(sigma), hi(sigma), quality, 0});
}

TEST(CanCrc, IsSaeJ1850WithItsCheckValue) {
  const char* check = "123456789";
  EXPECT_EQ(crc8_sae_j1850(reinterpret_cast<const std::uint8_t*>(check), 9), 0x4B);
  Frame f = pos_frame(1, 7, 8800, -5, 10000);
  EXPECT_EQ(frame_crc(f.id, f.data), f.data[0]);
}

TEST(CanCodec, EncodesTheDocumentedLayout) {
  TrackerSample s;
  s.tracker_id = 1;
  s.counter = 0x2A;
  s.position_m[0] = 0.88;
  s.position_m[1] = -0.0005;
  s.position_m[2] = 1.0;
  s.age_ns = 10 * kMs;
  s.sigma_m = 0.0015;
  s.quality_pct = 100;
  Frame p, st;
  encode(s, kDefaultIdBase, p, st);
  const Frame want_p = pos_frame(1, 0x2A, 8800, -5, 10000);
  const Frame want_s = status_frame(1, 0x2A, 1000, 150, 100);
  EXPECT_EQ(p.id, 0x302u);
  EXPECT_EQ(st.id, 0x303u);
  EXPECT_EQ(p.dlc, 8);
  EXPECT_EQ(p.data, want_p.data);
  EXPECT_EQ(st.data, want_s.data);
}

TEST(CanCodec, SendsNotAvailableForWhatTheWireCannotCarry) {
  TrackerSample s;
  s.position_m[0] = 3.3;  // beyond +-3.2767 m
  s.position_m[1] = std::nan("");
  s.age_ns = 700 * kMs;  // beyond 655.34 ms
  s.sigma_m = 0.0;
  s.quality_pct = 180;
  Frame p, st;
  encode(s, kDefaultIdBase, p, st);
  const RawSample r = raw_fields(1, p, st);
  EXPECT_EQ(r.position[0], kPositionNotAvailable);
  EXPECT_EQ(r.position[1], kPositionNotAvailable);
  EXPECT_EQ(r.position[2], 0);
  EXPECT_EQ(r.age, kU16NotAvailable);
  EXPECT_EQ(r.sigma, 0);
  EXPECT_EQ(r.quality, 100);
  s.sigma_m = 1e-7;  // a positive sigma below one bit is one bit, never "not available"
  encode(s, kDefaultIdBase, p, st);
  EXPECT_EQ(raw_fields(1, p, st).sigma, 1);
}

struct Rig {
  AssemblerParams params;
  SampleAssembler a;
  CanSample out{};
  Rig() : a(make()) { a.start(0); }
  static AssemblerParams make() {
    AssemblerParams p;
    p.tracker_ids = {1, 3};
    p.tracker_count = 2;
    return p;
  }
  Verdict pair(std::uint32_t t, std::uint8_t c, Nanos rx, std::uint16_t age = 1000,
               std::uint16_t sigma = 150, std::uint8_t q = 100, std::int16_t x = 8800) {
    EXPECT_EQ(a.process(pos_frame(t, c, x, 0, 10000), rx, out), Verdict::kPending);
    return a.process(status_frame(t, c, age, sigma, q), rx + 200'000, out);
  }
};

TEST(CanAssembler, ReassemblesAPairOntoTheHalClock) {
  Rig r;
  ASSERT_EQ(r.pair(1, 5, 50 * kMs, 1000), Verdict::kAccepted);
  EXPECT_EQ(r.out.obs.capture_stamp_ns, 40 * kMs);  // the BallPos's receive time less 10 ms
  EXPECT_DOUBLE_EQ(r.out.obs.position_m[0], 0.88);
  EXPECT_DOUBLE_EQ(r.out.obs.position_m[2], 1.0);
  EXPECT_FLOAT_EQ(r.out.obs.sigma_m, 0.0015f);
  EXPECT_EQ(r.out.tracker_id, 1u);
  EXPECT_EQ(r.out.counter, 5);
  EXPECT_EQ(r.out.obs.seq, 5u);
  EXPECT_EQ(r.a.counters().resyncs, 1u);  // the first sample starts the sequence
}

TEST(CanAssembler, CountersWrapAndUnwrapIntoTheSequence) {
  Rig r;
  ASSERT_EQ(r.pair(1, 254, 10 * kMs), Verdict::kAccepted);
  ASSERT_EQ(r.pair(1, 255, 15 * kMs), Verdict::kAccepted);
  ASSERT_EQ(r.pair(1, 0, 20 * kMs), Verdict::kAccepted);
  EXPECT_EQ(r.out.obs.seq, 256u);
  ASSERT_EQ(r.pair(1, 3, 35 * kMs), Verdict::kAccepted);  // two lost, passed
  EXPECT_EQ(r.out.obs.seq, 259u);
  EXPECT_EQ(r.a.counters().lost_samples, 2u);
}

TEST(CanAssembler, RejectsEveryBadFrameKindAndCountsIt) {
  Rig r;
  ASSERT_EQ(r.pair(1, 10, 10 * kMs), Verdict::kAccepted);
  Frame f = pos_frame(1, 11, 1, 2, 3);
  Frame g = f;
  g.id = 0x310;  // tracker 8: not configured
  g.data[0] = reference_crc(g.id, g.data);
  EXPECT_EQ(r.a.process(g, 11 * kMs, r.out), Verdict::kUnknownId);
  g = f;
  g.id |= kEffFlag;
  EXPECT_EQ(r.a.process(g, 11 * kMs, r.out), Verdict::kUnknownId);
  g = f;
  g.id |= kRtrFlag;
  EXPECT_EQ(r.a.process(g, 11 * kMs, r.out), Verdict::kUnknownId);
  g = f;
  g.dlc = 7;
  EXPECT_EQ(r.a.process(g, 11 * kMs, r.out), Verdict::kWrongDlc);
  g = f;
  g.data[4] ^= 0x10;
  EXPECT_EQ(r.a.process(g, 11 * kMs, r.out), Verdict::kBadCrc);
  // A BallStatus without its BallPos, and one whose BallPos had another counter.
  EXPECT_EQ(r.a.process(status_frame(1, 11, 1000, 150, 100), 12 * kMs, r.out), Verdict::kPartial);
  EXPECT_EQ(r.a.process(pos_frame(1, 11, 1, 2, 3), 13 * kMs, r.out), Verdict::kPending);
  EXPECT_EQ(r.a.process(status_frame(1, 12, 1000, 150, 100), 13 * kMs, r.out), Verdict::kPartial);
  // The waiting BallPos is replaced by the next one: one more partial sample.
  EXPECT_EQ(r.a.process(pos_frame(1, 13, 1, 2, 3), 14 * kMs, r.out), Verdict::kPending);
  EXPECT_EQ(r.a.counters().count(Verdict::kPartial), 3u);
  EXPECT_EQ(r.a.process(status_frame(1, 13, 1000, 150, 100), 14 * kMs, r.out), Verdict::kAccepted);
  EXPECT_EQ(r.pair(1, 13, 20 * kMs), Verdict::kRepeatedCounter);
  EXPECT_EQ(r.pair(1, 14, 25 * kMs, 0xFFFF), Verdict::kBadValue);          // age n/a
  EXPECT_EQ(r.pair(1, 15, 30 * kMs, 1000, 0), Verdict::kBadValue);         // sigma n/a
  EXPECT_EQ(r.pair(1, 16, 35 * kMs, 1000, 150, 101), Verdict::kBadValue);  // quality > 100
  EXPECT_EQ(r.pair(1, 17, 40 * kMs, 1000, 150, 100, kPositionNotAvailable), Verdict::kBadValue);
  EXPECT_EQ(r.pair(1, 18, 45 * kMs, 1000, 150, 0), Verdict::kNoBall);
  EXPECT_EQ(r.pair(1, 19, 50 * kMs, 1000, 60000), Verdict::kImplausible);            // sigma 0.6 m
  EXPECT_EQ(r.pair(1, 20, 55 * kMs, 1000, 150, 100, 31000), Verdict::kImplausible);  // x 3.1 m
  EXPECT_EQ(r.pair(1, 21, 60 * kMs, 20000), Verdict::kStale);                        // 200 ms old
  EXPECT_EQ(r.pair(1, 22, 61 * kMs, 5800),
            Verdict::kStampBackwards);                           // captured at 3 ms, before 4 ms
  EXPECT_EQ(r.pair(1, 40, 65 * kMs), Verdict::kSkippedCounter);  // jump 18 > 4
  EXPECT_EQ(r.pair(1, 41, 70 * kMs), Verdict::kAccepted);        // in sequence again
  r.a.note_bad_receive_stamp();
  const AssemblerCounters& c = r.a.counters();
  for (Verdict v : {Verdict::kUnknownId, Verdict::kWrongDlc, Verdict::kBadCrc,
                    Verdict::kRepeatedCounter, Verdict::kSkippedCounter, Verdict::kStale,
                    Verdict::kStampBackwards, Verdict::kBadReceiveStamp, Verdict::kNoBall}) {
    EXPECT_GE(c.count(v), 1u) << to_string(v);
  }
  EXPECT_EQ(c.count(Verdict::kUnknownId), 3u);
  EXPECT_EQ(c.count(Verdict::kBadValue), 4u);
  EXPECT_EQ(c.count(Verdict::kImplausible), 2u);
  EXPECT_EQ(c.count(Verdict::kAccepted), 3u);
  EXPECT_EQ(c.rejected(),
            c.count(Verdict::kUnknownId) + c.count(Verdict::kWrongDlc) + c.count(Verdict::kBadCrc) +
                c.count(Verdict::kPartial) + c.count(Verdict::kRepeatedCounter) +
                c.count(Verdict::kSkippedCounter) + c.count(Verdict::kBadValue) +
                c.count(Verdict::kImplausible) + c.count(Verdict::kStale) +
                c.count(Verdict::kStampBackwards) + c.count(Verdict::kBadReceiveStamp));
}

TEST(CanAssembler, LowQualityIsRejectedAboveTheNoBallHeartbeat) {
  AssemblerParams p;
  p.min_quality_pct = 50;
  SampleAssembler a(p);
  a.start(0);
  CanSample out;
  (void)a.process(pos_frame(1, 1, 1, 2, 3), 10 * kMs, out);
  EXPECT_EQ(a.process(status_frame(1, 1, 100, 150, 49), 10 * kMs, out), Verdict::kLowQuality);
}

TEST(CanAssembler, TrackersKeepTheirOwnSequencesAndFramesAreNeverMixed) {
  Rig r;
  ASSERT_EQ(r.a.process(pos_frame(1, 7, 100, 0, 0), 10 * kMs, r.out), Verdict::kPending);
  ASSERT_EQ(r.a.process(pos_frame(3, 7, 200, 0, 0), 10 * kMs, r.out), Verdict::kPending);
  ASSERT_EQ(r.a.process(status_frame(3, 7, 100, 150, 100), 10 * kMs, r.out), Verdict::kAccepted);
  EXPECT_EQ(r.out.tracker_id, 3u);
  EXPECT_DOUBLE_EQ(r.out.obs.position_m[0], 0.02);
  ASSERT_EQ(r.a.process(status_frame(1, 7, 100, 150, 100), 10 * kMs, r.out), Verdict::kAccepted);
  EXPECT_DOUBLE_EQ(r.out.obs.position_m[0], 0.01);
}

TEST(CanAssembler, ASilentTrackerTimesOutOnceAndResyncsOnItsNextSample) {
  Rig r;
  ASSERT_EQ(r.pair(1, 1, 10 * kMs), Verdict::kAccepted);
  ASSERT_EQ(r.pair(3, 1, 10 * kMs), Verdict::kAccepted);
  r.a.check_silence(100 * kMs);
  EXPECT_FALSE(r.a.any_silent());
  r.a.check_silence(111 * kMs);  // 101 ms after the last good pair
  EXPECT_TRUE(r.a.tracker(1)->silent);
  EXPECT_TRUE(r.a.tracker(3)->silent);
  r.a.check_silence(300 * kMs);
  EXPECT_EQ(r.a.counters().silent_timeouts, 2u);            // once per onset, not per poll
  ASSERT_EQ(r.pair(1, 90, 310 * kMs), Verdict::kAccepted);  // any counter after silence
  EXPECT_FALSE(r.a.tracker(1)->silent);
  EXPECT_TRUE(r.a.tracker(3)->silent);
}

TEST(CanAssembler, ATrackerThatNeverSpeaksTimesOutFromTheStart) {
  Rig r;
  r.a.check_silence(101 * kMs);
  EXPECT_EQ(r.a.counters().silent_timeouts, 2u);
}

TEST(CanAssembler, ABallPosWaitingPastThePairWindowIsAPartialSample) {
  Rig r;
  ASSERT_EQ(r.a.process(pos_frame(1, 1, 1, 2, 3), 10 * kMs, r.out), Verdict::kPending);
  r.a.check_silence(111 * kMs);
  EXPECT_EQ(r.a.counters().count(Verdict::kPartial), 1u);
  EXPECT_EQ(r.a.process(status_frame(1, 1, 100, 150, 100), 112 * kMs, r.out), Verdict::kPartial);
}

TEST(CanAssembler, ProcessesFramesWithoutAllocating) {
  ASSERT_TRUE(core::alloc::hooked());
  ASSERT_TRUE(core::alloc::self_test());
  Rig r;
  const std::uint64_t before = core::alloc::count();
  {
    core::alloc::Scope scope;
    for (int k = 0; k < 1000; ++k) {
      (void)r.pair(1, static_cast<std::uint8_t>(k), (10 + 5 * k) * kMs);
      r.a.check_silence((11 + 5 * k) * kMs);
    }
  }
  EXPECT_EQ(core::alloc::count() - before, 0u);
  EXPECT_EQ(r.a.counters().count(Verdict::kAccepted), 1000u);
}

TEST(CanAssembler, ParamsAreValidated) {
  AssemblerParams p;
  EXPECT_STREQ(invalid_params(p), "");
  p.id_base = 0x7F0;
  EXPECT_STRNE(invalid_params(p), "");
  p = {};
  p.tracker_ids = {2, 2};
  p.tracker_count = 2;
  EXPECT_STRNE(invalid_params(p), "");
  p.tracker_ids = {16};
  p.tracker_count = 1;
  EXPECT_STRNE(invalid_params(p), "");
}

// Recorded error frames, as linux/can/error.h lays them out and a controller driver sends them.
TEST(CanErrorFrames, DecodeIntoTheDocumentedFaults) {
  auto frame = [](std::uint32_t cls, std::uint8_t ctrl) {
    Frame f;
    f.id = kErrFlag | cls;
    f.dlc = 8;
    f.data[1] = ctrl;
    return f;
  };
  EXPECT_EQ(decode_error_frame(frame(err::kBusOff, 0)),
            1u << static_cast<unsigned>(CanFault::kBusOff));
  const CanFaultBits passive = decode_error_frame(frame(err::kController, err::kCtrlRxPassive));
  EXPECT_TRUE(has(passive, CanFault::kErrorPassive));
  EXPECT_FALSE(has(passive, CanFault::kBusOff));
  EXPECT_TRUE(has(decode_error_frame(frame(err::kController, err::kCtrlTxWarning)),
                  CanFault::kErrorWarning));
  EXPECT_TRUE(has(decode_error_frame(frame(err::kController, err::kCtrlRxOverflow)),
                  CanFault::kControllerOverflow));
  EXPECT_TRUE(
      has(decode_error_frame(frame(err::kController, err::kCtrlActive)), CanFault::kErrorActive));
  EXPECT_TRUE(has(decode_error_frame(frame(err::kRestarted, 0)), CanFault::kRestarted));
  for (std::uint32_t cls : {err::kProtocol, err::kBusError, err::kNoAck, err::kTransceiver,
                            err::kLostArbitration, err::kTxTimeout}) {
    EXPECT_EQ(decode_error_frame(frame(cls, 0)), 1u << static_cast<unsigned>(CanFault::kBusError))
        << cls;
  }
  // Controller status is read only when the class says so; a data frame reports nothing.
  EXPECT_EQ(decode_error_frame(frame(err::kBusOff, err::kCtrlRxPassive)),
            1u << static_cast<unsigned>(CanFault::kBusOff));
  Frame data = frame(0, err::kCtrlRxPassive);
  data.id = 0x302;
  EXPECT_EQ(decode_error_frame(data), 0u);
}

TEST(CanReceiveAge, IsTheRealtimeDifferenceBoundedByTheCallersMaximum) {
  const timespec stamp{100, 900'000'000};
  EXPECT_EQ(receive_age(stamp, timespec{101, 100'000'000}, 1'000'000'000).age_ns, 200'000'000);
  EXPECT_TRUE(receive_age(stamp, timespec{101, 100'000'000}, 1'000'000'000).valid);
  EXPECT_FALSE(
      receive_age(stamp, timespec{100, 800'000'000}, 1'000'000'000).valid);  // clock stepped back
  EXPECT_FALSE(receive_age(stamp, timespec{102, 0}, 1'000'000'000).valid);   // beyond the maximum
  EXPECT_FALSE(receive_age(timespec{0, 0}, timespec{102, 0}, 1'000'000'000).valid);  // no stamp
}

}  // namespace
}  // namespace juggler::can
