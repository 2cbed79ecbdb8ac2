#include "juggler/fri/time_sync.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <functional>
#include <random>
#include <vector>

namespace juggler::fri {
namespace {

constexpr hal::Nanos kUs = 1'000;
constexpr hal::Nanos kMs = 1'000'000;
constexpr hal::Nanos kPeriod = kMs;  // 1 kHz, the shortest FRI send period

// One monitoring message: the robot's stamp, when it was really sampled on the host clock, and
// when it was received there.
struct Msg {
  hal::Nanos robot;
  hal::Nanos true_host;
  hal::Nanos receive;
};

// A robot clock at 1 kHz; host = robot * (1 + drift) + offset, plus a positive transport delay
// (a minimum and an exponential extra).
std::vector<Msg> stream(int n, double drift, double mean_extra_us, unsigned seed,
                        hal::Nanos min_delay = 40 * kUs) {
  std::mt19937 rng(seed);
  std::exponential_distribution<double> extra_us(1.0 / mean_extra_us);
  const hal::Nanos offset = 3'000'000'000;
  std::vector<Msg> out;
  for (int k = 0; k < n; ++k) {
    const hal::Nanos robot = 1'000'000'000 + static_cast<hal::Nanos>(k) * kPeriod;
    const auto true_host =
        static_cast<hal::Nanos>(static_cast<double>(robot) * (1 + drift)) + offset;
    out.push_back(
        {robot, true_host, true_host + min_delay + static_cast<hal::Nanos>(extra_us(rng) * 1e3)});
  }
  return out;
}

std::vector<hal::Nanos> map_all(TimeSync& sync, const std::vector<Msg>& msgs) {
  std::vector<hal::Nanos> mapped;
  for (const Msg& m : msgs) mapped.push_back(sync.update(m.robot, m.receive));
  return mapped;
}

// After warm-up the mapped stamp is never before the true sample time and at most the minimum
// delay plus a little after it; never after the receive time. Returns the worst lateness.
hal::Nanos check_tracking(const std::vector<Msg>& msgs, const std::vector<hal::Nanos>& mapped,
                          std::size_t from) {
  hal::Nanos worst_late = 0;
  for (std::size_t k = 0; k < msgs.size(); ++k) {
    EXPECT_LE(mapped[k], msgs[k].receive) << k;
    if (k < from) continue;
    const hal::Nanos err = mapped[k] - msgs[k].true_host;
    EXPECT_GE(err, 0) << k;
    worst_late = std::max(worst_late, err);
  }
  return worst_late;
}

TEST(TimeSync, TracksOffsetAndDriftWithinTheMinimumDelay) {
  TimeSync sync;
  const auto msgs = stream(20'000, 50e-6, 200.0, 7);  // 20 s, 50 ppm, mean extra delay 200 us
  const auto mapped = map_all(sync, msgs);
  EXPECT_LT(check_tracking(msgs, mapped, 2'000), 40 * kUs + 60 * kUs);
  EXPECT_NEAR(sync.drift(), 50e-6, 20e-6);
  EXPECT_EQ(sync.outliers(), 0u);  // jitter alone is never an outlier
  EXPECT_EQ(sync.steps(), 0u);
}

TEST(TimeSync, Tracks100PpmDriftEitherWayWithJitter) {
  for (const double drift : {100e-6, -100e-6}) {
    TimeSync sync;
    const auto msgs = stream(20'000, drift, 200.0, 11);
    const auto mapped = map_all(sync, msgs);
    EXPECT_LT(check_tracking(msgs, mapped, 2'000), 40 * kUs + 60 * kUs) << drift;
    EXPECT_NEAR(sync.drift(), drift, 20e-6);
    EXPECT_EQ(sync.outliers(), 0u) << drift;
  }
}

// Feeds `clean` to one TimeSync and `clean` with the stamps of [at, at + n) replaced by
// `bad(k)` to another; returns both mappings.
template <class Bad>
std::pair<std::vector<hal::Nanos>, std::vector<hal::Nanos>> with_and_without(
    const std::vector<Msg>& clean, std::size_t at, std::size_t n, Bad bad, TimeSync& spiked) {
  TimeSync reference;
  std::vector<Msg> dirty = clean;
  for (std::size_t k = at; k < at + n; ++k) dirty[k].robot = bad(k, clean[k].robot);
  return {map_all(reference, clean), map_all(spiked, dirty)};
}

void expect_within_a_period(const std::vector<hal::Nanos>& ref, const std::vector<hal::Nanos>& got,
                            std::size_t spike_begin, std::size_t spike_end) {
  // After the spikes the estimate is where it would have been, to within the rise it did not
  // make over the skipped messages (200 ppm of their time) and a rounding.
  const auto skipped_rise =
      static_cast<hal::Nanos>(200e-6 * static_cast<double>((spike_end - spike_begin) * kPeriod));
  for (std::size_t k = 0; k < ref.size(); ++k) {
    const hal::Nanos diff = std::llabs(got[k] - ref[k]);
    EXPECT_LT(diff, kPeriod) << k;
    if (k < spike_begin) {
      EXPECT_EQ(diff, 0) << k;
    } else if (k >= spike_end) {
      EXPECT_LE(diff, skipped_rise + 10) << k;
    }
  }
}

TEST(TimeSync, OneStampASecondAheadOrBehindMovesTheMappedStampsByLessThanAPeriod) {
  const auto clean = stream(6'000, 50e-6, 100.0, 3);
  for (const hal::Nanos spike : {hal::kNanosPerSecond, -hal::kNanosPerSecond}) {
    TimeSync sync;
    const auto [ref, got] = with_and_without(
        clean, 4'000, 1, [&](std::size_t, hal::Nanos t) { return t + spike; }, sync);
    expect_within_a_period(ref, got, 4'000, 4'001);
    EXPECT_EQ(sync.outliers(), 1u) << spike;
    EXPECT_EQ(sync.steps(), 0u);
    EXPECT_EQ(sync.backwards(), spike < 0 ? 1u : 0u);
  }
}

TEST(TimeSync, ABurstOfWrongStampsIsRejectedWhole) {
  const auto clean = stream(6'000, 50e-6, 100.0, 5);
  const std::size_t burst = 15;  // one less than step_confirm_messages
  // The same wrong offset throughout (a burst that agrees with itself), either way, and garbage.
  std::mt19937 rng(9);
  std::uniform_int_distribution<hal::Nanos> garbage(-10 * hal::kNanosPerSecond,
                                                    10 * hal::kNanosPerSecond);
  const std::vector<std::function<hal::Nanos(std::size_t, hal::Nanos)>> kinds = {
      [](std::size_t, hal::Nanos t) { return t + hal::kNanosPerSecond; },
      [](std::size_t, hal::Nanos t) { return t - hal::kNanosPerSecond; },
      [&](std::size_t, hal::Nanos t) { return t + garbage(rng); },
  };
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    TimeSync sync;
    const auto [ref, got] = with_and_without(clean, 4'000, burst, kinds[i], sync);
    expect_within_a_period(ref, got, 4'000, 4'000 + burst);
    EXPECT_EQ(sync.outliers(), burst) << i;
    EXPECT_EQ(sync.steps(), 0u) << i;
  }
}

TEST(TimeSync, AdoptsAGenuineClockStepWithinTheConfirmingMessages) {
  const TimeSyncParams params;
  const std::size_t confirm = params.step_confirm_messages;
  // The controller's clock re-set an hour forward, an hour back, and 5 ms back (its stamps go
  // backwards for five messages, then forward again, 5 ms behind).
  for (const hal::Nanos step :
       {3600 * hal::kNanosPerSecond, -3600 * hal::kNanosPerSecond, -5 * kMs}) {
    auto msgs = stream(8'000, 50e-6, 100.0, 13);
    const std::size_t at = 4'000;
    for (std::size_t k = at; k < msgs.size(); ++k) msgs[k].robot += step;
    TimeSync sync(params);
    const auto mapped = map_all(sync, msgs);
    // Across the step every stamp stays within a period of the truth (while it is confirmed,
    // from the receive times), and once adopted (at most `confirm` messages) it tracks again.
    for (std::size_t k = 2'000; k < msgs.size(); ++k) {
      EXPECT_LT(std::llabs(mapped[k] - msgs[k].true_host), kPeriod) << step << " " << k;
    }
    EXPECT_LT(check_tracking(msgs, mapped, at + confirm), 40 * kUs + 60 * kUs) << step;
    EXPECT_EQ(sync.steps(), 1u) << step;
    EXPECT_EQ(sync.outliers(), confirm) << step;
  }
}

TEST(TimeSync, AWrongFirstStampIsCorrectedLikeAStep) {
  auto msgs = stream(4'000, 0.0, 100.0, 17);
  msgs[0].robot += hal::kNanosPerSecond;  // the very first message is a second ahead
  TimeSync sync;
  const auto mapped = map_all(sync, msgs);
  EXPECT_EQ(sync.steps(), 1u);
  EXPECT_LT(check_tracking(msgs, mapped, 1 + TimeSyncParams{}.step_confirm_messages + 1'000),
            40 * kUs + 60 * kUs);
}

TEST(TimeSync, IgnoresStampsGoingBackwards) {
  TimeSync sync;
  (void)sync.update(10'000'000, 20'000'000);
  // 300 ns slower than the first: the estimate rises by the 200 ppm of 1 ms, 200 ns, so this
  // message is mapped 100 ns before its receipt.
  EXPECT_EQ(sync.update(11'000'000, 21'000'300), 21'000'200);
  const hal::Nanos off = sync.offset_ns();
  const hal::Nanos mapped = sync.update(5'000'000, 22'000'000);
  EXPECT_EQ(sync.backwards(), 1u);
  EXPECT_EQ(sync.outliers(), 1u);
  EXPECT_EQ(sync.offset_ns(), off);
  // Its stamp is not believed: mapped as received, with the last consistent message's delay.
  EXPECT_EQ(mapped, 22'000'000 - 100);
}

}  // namespace
}  // namespace juggler::fri
