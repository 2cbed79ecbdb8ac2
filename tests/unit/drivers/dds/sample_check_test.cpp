// The DDS ball sample check and the tracker clock mapping, without DDS (pure functions).
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "juggler/dds/sample_check.hpp"

namespace juggler::dds {
namespace {

constexpr Nanos kMs = 1'000'000;

RawBallSample sample(std::uint32_t seq, Nanos capture_ns, std::uint32_t tracker = 1) {
  return RawBallSample{tracker, capture_ns, seq, {0.9, 0.1, 1.2}, 0.002f};
}

SampleCheckParams same_clock() {
  SampleCheckParams p;
  p.clock = TrackerClock::kSameAsHal;
  return p;
}

TrackerIds ids(std::initializer_list<std::uint32_t> list) {
  TrackerIds t{};
  t.count = 0;
  for (std::uint32_t id : list) t.ids[t.count++] = id;
  return t;
}

TEST(SampleCheck, AcceptsAGoodSampleAndCopiesIt) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  ASSERT_EQ(f.process(sample(7, 1000 * kMs), 1001 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(obs.capture_stamp_ns, 1000 * kMs);
  EXPECT_EQ(obs.seq, 7u);
  EXPECT_DOUBLE_EQ(obs.position_m[0], 0.9);
  EXPECT_DOUBLE_EQ(obs.position_m[2], 1.2);
  EXPECT_FLOAT_EQ(obs.sigma_m, 0.002f);
  EXPECT_EQ(f.counters().count(Verdict::kAccepted), 1u);
  EXPECT_EQ(f.counters().new_tracks, 1u);
  EXPECT_EQ(f.counters().last_age_ns, 1 * kMs);
  EXPECT_EQ(f.counters().last_raw_capture_ns, 1000 * kMs);
}

TEST(SampleCheck, RejectsNonFiniteAndImplausibleAndCountsEach) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  RawBallSample s = sample(1, 1000 * kMs);
  s.position_m[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(f.process(s, 1000 * kMs, obs), Verdict::kNonFinite);
  s = sample(2, 1000 * kMs);
  s.sigma_m = std::numeric_limits<float>::infinity();
  EXPECT_EQ(f.process(s, 1000 * kMs, obs), Verdict::kNonFinite);
  s = sample(3, 1000 * kMs);
  s.position_m[2] = 6.0;  // outside the 5 m box
  EXPECT_EQ(f.process(s, 1000 * kMs, obs), Verdict::kImplausible);
  s = sample(4, 1000 * kMs);
  s.sigma_m = 0.0f;
  EXPECT_EQ(f.process(s, 1000 * kMs, obs), Verdict::kImplausible);
  s.sigma_m = 0.8f;  // above max_sigma_m
  EXPECT_EQ(f.process(s, 1000 * kMs, obs), Verdict::kImplausible);
  EXPECT_EQ(f.counters().count(Verdict::kNonFinite), 2u);
  EXPECT_EQ(f.counters().count(Verdict::kImplausible), 3u);
  EXPECT_EQ(f.counters().rejected(), 5u);
  EXPECT_EQ(f.track(1), nullptr);  // a rejected sample creates no track
}

TEST(SampleCheck, RejectsDuplicateOutOfOrderAndBackwardsStamps) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  ASSERT_EQ(f.process(sample(10, 1000 * kMs), 1001 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.process(sample(10, 1000 * kMs), 1002 * kMs, obs), Verdict::kDuplicate);
  EXPECT_EQ(f.process(sample(9, 990 * kMs), 1002 * kMs, obs), Verdict::kOutOfOrder);
  EXPECT_EQ(f.process(sample(11, 999 * kMs), 1003 * kMs, obs), Verdict::kStampBackwards);
  ASSERT_EQ(f.process(sample(12, 1010 * kMs), 1011 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(obs.seq, 12u);  // a gap (11 never accepted) is fine: lost samples
  EXPECT_EQ(f.counters().count(Verdict::kDuplicate), 1u);
  EXPECT_EQ(f.counters().count(Verdict::kOutOfOrder), 1u);
  EXPECT_EQ(f.counters().count(Verdict::kStampBackwards), 1u);
  EXPECT_EQ(f.track(1)->last_seq, 12u);
}

TEST(SampleCheck, SequenceWrapIsForwardNotARestart) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  ASSERT_EQ(f.process(sample(0xffffffffu, 1000 * kMs), 1000 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.process(sample(0u, 1001 * kMs), 1001 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.process(sample(0xffffffffu, 1000 * kMs), 1002 * kMs, obs), Verdict::kOutOfOrder);
}

TEST(SampleCheck, BigBackwardsJumpIsATrackerRestartPassedThroughAndCounted) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  for (std::uint32_t k = 0; k < 500; ++k) {
    ASSERT_EQ(f.process(sample(k, (1000 + k) * kMs), (1000 + k) * kMs, obs), Verdict::kAccepted);
  }
  // Restarted at once (no gap): sequence 0 again, 436 steps back: >= restart_min_jump (64).
  EXPECT_EQ(f.process(sample(0, 1500 * kMs), 1500 * kMs, obs), Verdict::kRestart);
  EXPECT_EQ(obs.seq, 0u);
  EXPECT_EQ(obs.capture_stamp_ns, 1500 * kMs);
  EXPECT_EQ(f.process(sample(1, 1501 * kMs), 1501 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.counters().count(Verdict::kRestart), 1u);
  EXPECT_EQ(f.counters().rejected(), 0u);
}

TEST(SampleCheck, SmallStepBackAfterAQuietGapIsARestart) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  for (std::uint32_t k = 0; k < 20; ++k) {
    ASSERT_EQ(f.process(sample(k, (1000 + k) * kMs), (1000 + k) * kMs, obs), Verdict::kAccepted);
  }
  // 10 back within the gap: reordering.
  EXPECT_EQ(f.process(sample(9, 1100 * kMs), 1100 * kMs, obs), Verdict::kOutOfOrder);
  // 10 back after 0.6 s of silence (restart_gap 0.5 s): the tracker came back from the start.
  EXPECT_EQ(f.process(sample(9, 1700 * kMs), 1700 * kMs, obs), Verdict::kRestart);
  EXPECT_EQ(f.process(sample(10, 1701 * kMs), 1701 * kMs, obs), Verdict::kAccepted);
}

TEST(SampleCheck, ANewTrackerIdIsItsOwnTrack) {
  SampleCheckParams p = same_clock();
  p.tracker_ids = ids({1, 2});
  SampleFilter f(p);
  hal::BallObservation obs{};
  ASSERT_EQ(f.process(sample(100, 1000 * kMs, 1), 1000 * kMs, obs), Verdict::kAccepted);
  // Tracker 2 starts at 0: not out of order (another track), not a restart of tracker 1.
  EXPECT_EQ(f.process(sample(0, 1001 * kMs, 2), 1001 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.process(sample(101, 1002 * kMs, 1), 1002 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.counters().new_tracks, 2u);
  EXPECT_EQ(f.track(2)->last_seq, 0u);
  EXPECT_EQ(f.track(1)->last_seq, 101u);
}

TEST(SampleCheck, AcceptsOnlyTheConfiguredTrackerIdsByDefaultOne) {
  SampleFilter f(same_clock());  // tracker_ids: [1]
  hal::BallObservation obs{};
  obs.seq = 12345;
  // A foreign tracker's perfectly good sample is rejected before anything else is looked at.
  EXPECT_EQ(f.process(sample(0, 1000 * kMs, 99), 1000 * kMs, obs), Verdict::kForeignTracker);
  EXPECT_EQ(obs.seq, 12345u);  // nothing written
  EXPECT_EQ(f.track(99), nullptr);
  EXPECT_EQ(f.counters().new_tracks, 0u);
  // Even a bad one: it is foreign first.
  RawBallSample nan = sample(1, 1000 * kMs, 0);
  nan.position_m[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(f.process(nan, 1000 * kMs, obs), Verdict::kForeignTracker);
  EXPECT_EQ(f.process(sample(0, 1000 * kMs, 1), 1000 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.counters().count(Verdict::kForeignTracker), 2u);
  EXPECT_EQ(f.counters().rejected(), 2u);
  EXPECT_STREQ(to_string(Verdict::kForeignTracker), "foreign_tracker");
}

TEST(SampleCheck, AForeignTrackerCannotTouchTheConfiguredTrack) {
  SampleFilter f(same_clock());
  hal::BallObservation obs{};
  for (std::uint32_t k = 0; k < 100; ++k) {
    ASSERT_EQ(f.process(sample(k, (1000 + k) * kMs), (1000 + k) * kMs, obs), Verdict::kAccepted);
  }
  const TrackState before = *f.track(1);
  // A foreign publisher on the same topic, as close to tracker 1 as it gets: its sequence
  // numbers would look like a restart of tracker 1, its stamps are current.
  for (std::uint32_t k = 0; k < 50; ++k) {
    EXPECT_EQ(f.process(sample(k, (1100 + k) * kMs, 2), (1100 + k) * kMs, obs),
              Verdict::kForeignTracker);
  }
  EXPECT_EQ(f.track(1)->last_seq, before.last_seq);
  EXPECT_EQ(f.track(1)->last_capture_ns, before.last_capture_ns);
  EXPECT_EQ(f.track(1)->last_accept_receive_ns, before.last_accept_receive_ns);
  EXPECT_EQ(f.counters().restarts, 0u);
  EXPECT_EQ(f.counters().count(Verdict::kForeignTracker), 50u);
  EXPECT_EQ(f.process(sample(100, 1200 * kMs), 1200 * kMs, obs), Verdict::kAccepted);
}

TEST(SampleCheck, EveryConfiguredTrackerHasItsSlot) {
  SampleCheckParams p = same_clock();
  p.tracker_ids = ids({10, 11, 12, 13, 14, 15, 16, 17});  // the most there can be
  SampleFilter f(p);
  hal::BallObservation obs{};
  // Foreign ids first: they take no slot, so every configured one still finds its own.
  for (std::uint32_t id = 0; id < 10; ++id) {
    EXPECT_EQ(f.process(sample(0, 1000 * kMs, id), 1000 * kMs, obs), Verdict::kForeignTracker);
  }
  for (std::uint32_t id = 10; id < 18; ++id) {
    EXPECT_EQ(f.process(sample(0, 1000 * kMs, id), 1000 * kMs, obs), Verdict::kAccepted) << id;
    EXPECT_NE(f.track(id), nullptr);
  }
  EXPECT_EQ(f.counters().new_tracks, 8u);
  EXPECT_EQ(f.counters().count(Verdict::kForeignTracker), 10u);
}

TEST(SampleCheck, ThePureCheckRejectsAForeignIdWhateverTheTrack) {
  TrackState t;
  t.active = true;
  t.tracker_id = 7;
  t.last_seq = 5;
  const CheckResult r = check_sample(t, sample(6, 100, 7), 200, same_clock());  // ids: [1]
  EXPECT_EQ(r.verdict, Verdict::kForeignTracker);
  EXPECT_EQ(r.next.last_seq, 5u);
  EXPECT_FALSE(r.restart);
}

TEST(SampleCheck, SameClockRejectsStaleAndFutureStamps) {
  SampleFilter f(same_clock());  // max age 100 ms, future tolerance 5 ms
  hal::BallObservation obs{};
  EXPECT_EQ(f.process(sample(1, 1000 * kMs), 1101 * kMs, obs), Verdict::kStale);
  EXPECT_EQ(f.process(sample(2, 1000 * kMs), 994 * kMs, obs), Verdict::kFuture);
  EXPECT_EQ(f.process(sample(3, 1000 * kMs), 1099 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(f.counters().count(Verdict::kStale), 1u);
  EXPECT_EQ(f.counters().count(Verdict::kFuture), 1u);
}

TEST(ClockMapping, MapsAForeignClockByItsOffsetAndFlagsADelayedSampleStale) {
  SampleCheckParams p;  // kEstimate
  SampleFilter f(p);
  hal::BallObservation obs{};
  // The tracker's clock reads 5000 s more than the HAL clock; transport 50..80 us.
  const Nanos tracker_minus_hal = 5000 * hal::kNanosPerSecond;
  const Nanos latency[] = {80'000, 60'000, 50'000, 70'000, 55'000};
  for (int k = 0; k < 100; ++k) {
    const Nanos hal_capture = 1000 * kMs + k * 10 * kMs;
    const Nanos rx = hal_capture + latency[k % 5];
    const Verdict v =
        f.process(sample(static_cast<std::uint32_t>(k), hal_capture + tracker_minus_hal), rx, obs);
    if (k < 8) {  // held back while the clock locks (clock_sync_samples)
      ASSERT_EQ(v, Verdict::kClockSync) << k;
      continue;
    }
    ASSERT_EQ(v, Verdict::kAccepted) << k;
    // Mapped onto the HAL clock: late by at most the minimum latency seen so far, never early.
    EXPECT_GE(obs.capture_stamp_ns, hal_capture) << k;
    EXPECT_LE(obs.capture_stamp_ns, hal_capture + 80'000) << k;
    // After the 50 us minimum the estimate may creep up 200 ppm * 10 ms = 2 us per sample
    // until the next minimum (every 5 samples).
    if (k >= 2) {
      EXPECT_LE(obs.capture_stamp_ns - hal_capture, 50'000 + 5 * 2'000) << k;
    }
  }
  // One sample held up 150 ms in transit: its raw stamp is fine, its age on the HAL clock is not.
  const Nanos offset_before = f.track(1)->clock.offset_ns;
  const Nanos hal_capture = 2000 * kMs;
  EXPECT_EQ(f.process(sample(100, hal_capture + tracker_minus_hal), hal_capture + 150 * kMs, obs),
            Verdict::kStale);
  EXPECT_EQ(f.counters().count(Verdict::kStale), 1u);
  // The stale sample did not move the clock estimate.
  EXPECT_EQ(f.track(1)->clock.offset_ns, offset_before);
  EXPECT_GE(offset_before, -tracker_minus_hal + 50'000);
  EXPECT_LE(offset_before, -tracker_minus_hal + 60'000);
}

TEST(ClockMapping, FollowsDriftInBothDirections) {
  for (const double drift_ppm : {+100.0, -100.0}) {
    SampleCheckParams p;
    p.max_drift_ppm = 200.0;
    SampleFilter f(p);
    hal::BallObservation obs{};
    Nanos worst = 0;
    // 60 s at 100 Hz; the tracker's clock runs at (1 - drift) of the HAL rate, 60 us latency.
    for (int k = 0; k < 6000; ++k) {
      const Nanos hal_capture = 1000 * kMs + k * 10 * kMs;
      const auto tracker =
          static_cast<Nanos>(static_cast<double>(hal_capture) * (1.0 - drift_ppm * 1e-6));
      ASSERT_TRUE(updates_track(
          f.process(sample(static_cast<std::uint32_t>(k), tracker), hal_capture + 60'000, obs)));
      if (k > 100) worst = std::max(worst, std::abs(obs.capture_stamp_ns - (hal_capture + 60'000)));
    }
    // Slow tracker clock: the estimate climbs at up to 200 ppm, so it stays within one step
    // (10 ms * 200 ppm = 2 us) of the truth; fast clock: new minima every sample, exact.
    EXPECT_LE(worst, 5'000) << drift_ppm;
    EXPECT_NEAR(f.track(1)->clock.drift_ppm(), drift_ppm, 5.0);
  }
}

TEST(ClockMapping, ARestartRelocksTheClock) {
  SampleFilter f(SampleCheckParams{});
  hal::BallObservation obs{};
  for (std::uint32_t k = 0; k < 200; ++k) {
    ASSERT_EQ(f.process(sample(k, k * 10 * kMs), 1000 * kMs + k * 10 * kMs + 60'000, obs),
              k < 8 ? Verdict::kClockSync : Verdict::kAccepted);
  }
  // The tracker restarted with its clock reset to 0 as well: without relocking every sample
  // would look 3 s old. The new lock holds the first 8 back again.
  EXPECT_EQ(f.process(sample(0, 0), 3000 * kMs, obs), Verdict::kClockSync);
  EXPECT_EQ(f.counters().restarts, 1u);
  for (std::uint32_t k = 1; k < 8; ++k) {
    EXPECT_EQ(f.process(sample(k, k * 10 * kMs), 3000 * kMs + k * 10 * kMs, obs),
              Verdict::kClockSync);
  }
  EXPECT_EQ(f.process(sample(8, 80 * kMs), 3080 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(obs.capture_stamp_ns, 3080 * kMs);
  EXPECT_EQ(f.counters().rejected(), 0u);
  EXPECT_EQ(f.counters().count(Verdict::kClockSync), 16u);
}

TEST(ClockMapping, ABatchAtStartDoesNotMakeTwoSamplesShareAStamp) {
  SampleFilter f(SampleCheckParams{});
  hal::BallObservation obs{};
  // Tracker at 500 Hz; the first 12 samples arrive in one poll after a 30 ms stall, then each in
  // the next 1 ms poll after it was taken (60 us transport).
  Nanos last = std::numeric_limits<Nanos>::min();
  int accepted_n = 0;
  for (int k = 0; k < 100; ++k) {
    const Nanos cap = 2 * k * kMs;
    const Nanos rx = k < 12 ? 30 * kMs : ((cap + 60'000) / kMs + 1) * kMs;
    const Verdict v = f.process(sample(static_cast<std::uint32_t>(k), cap + 777), rx, obs);
    ASSERT_TRUE(updates_track(v)) << k;
    if (v != Verdict::kAccepted) continue;
    ++accepted_n;
    EXPECT_GT(obs.capture_stamp_ns, last) << k;
    EXPECT_LE(obs.capture_stamp_ns, rx) << k;
    EXPECT_EQ(obs.capture_stamp_ns, cap + kMs) << k;  // the offset settled on the 1 ms poll delay
    last = obs.capture_stamp_ns;
  }
  // The batch counts as one reception: 7 more distinct ones before anything passes.
  EXPECT_EQ(accepted_n, 100 - 12 - 7);
}

TEST(ClockMapping, HoldsBackASampleThatAClockStepWouldMapBeforeTheLastOne) {
  SampleCheckParams p;
  p.clock_sync_samples = 2;
  SampleFilter f(p);
  hal::BallObservation obs{};
  // Locked while the transport was slow (20 ms); samples 10 ms apart.
  EXPECT_EQ(f.process(sample(0, 0), 1020 * kMs, obs), Verdict::kClockSync);
  EXPECT_EQ(f.process(sample(1, 10 * kMs), 1030 * kMs, obs), Verdict::kClockSync);
  ASSERT_EQ(f.process(sample(2, 20 * kMs), 1040 * kMs, obs), Verdict::kAccepted);
  EXPECT_EQ(obs.capture_stamp_ns, 1040 * kMs);
  // Sample 3 comes in the same poll as sample 2: it shows the offset is 10 ms smaller, as much
  // as the spacing, so it would map onto the very stamp sample 2 was passed on with.
  EXPECT_EQ(f.process(sample(3, 30 * kMs), 1040 * kMs, obs), Verdict::kClockStep);
  EXPECT_EQ(f.track(1)->clock.offset_ns, 1010 * kMs);  // learnt all the same
  EXPECT_EQ(f.track(1)->last_seq, 3u);
  ASSERT_EQ(f.process(sample(4, 50 * kMs), 1050 * kMs + 60'000, obs), Verdict::kAccepted);
  EXPECT_EQ(obs.capture_stamp_ns, 1050 * kMs + 60'000);
  EXPECT_EQ(f.counters().count(Verdict::kClockStep), 1u);
  EXPECT_EQ(f.counters().rejected(), 0u);
}

TEST(SampleCheck, PureFunctionLeavesTheTrackUnchangedOnReject) {
  TrackState t;
  t.active = true;
  t.tracker_id = 1;
  t.last_seq = 5;
  t.last_capture_ns = 100;
  const CheckResult r = check_sample(t, sample(5, 100), 200, same_clock());
  EXPECT_EQ(r.verdict, Verdict::kDuplicate);
  EXPECT_EQ(r.next.last_seq, 5u);
  EXPECT_EQ(r.next.last_capture_ns, 100);
  EXPECT_STREQ(to_string(r.verdict), "duplicate");
}

TEST(SampleCheck, ExtremeStampsDoNotOverflow) {
  SampleFilter f(SampleCheckParams{});
  hal::BallObservation obs{};
  const Nanos lo = std::numeric_limits<Nanos>::min();
  const Nanos hi = std::numeric_limits<Nanos>::max();
  // The offset saturates, so the mapped age does too: absurd stamps end up stale or future.
  EXPECT_EQ(f.process(sample(1, lo), hi, obs), Verdict::kStale);
  EXPECT_EQ(f.process(sample(2, hi), lo, obs), Verdict::kFuture);
  SampleFilter g(same_clock());
  EXPECT_EQ(g.process(sample(1, lo), hi, obs), Verdict::kStale);
  EXPECT_EQ(g.process(sample(2, hi), lo, obs), Verdict::kFuture);
}

}  // namespace
}  // namespace juggler::dds
