// Which cycles the live-state publisher sends at its rate (StateDecimator), without DDS.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "juggler/dds/state_decimator.hpp"

namespace juggler::dds {
namespace {

constexpr hal::Nanos kMs = 1'000'000;
constexpr hal::Nanos kT0 = 530'970'000'123;  // a monotonic clock's time, not 0

// The stamps `d` picks out of `cycles` cycles `period_ns` apart from kT0, each moved by jitter(k).
template <class Jitter>
std::vector<hal::Nanos> picked(StateDecimator& d, int cycles, hal::Nanos period_ns, Jitter jitter) {
  std::vector<hal::Nanos> out;
  for (int k = 0; k < cycles; ++k) {
    const hal::Nanos stamp = kT0 + k * period_ns + jitter(k);
    if (d.take(stamp)) out.push_back(stamp);
  }
  return out;
}
std::vector<hal::Nanos> picked(StateDecimator& d, int cycles, hal::Nanos period_ns) {
  return picked(d, cycles, period_ns, [](int) { return hal::Nanos{0}; });
}

TEST(StateDecimator, PicksEveryTwentiethCycleOfA1kHzLoopAt50Hz) {
  StateDecimator d(50.0);
  const std::vector<hal::Nanos> p = picked(d, 10'000, kMs);
  ASSERT_EQ(p.size(), 500u);
  EXPECT_EQ(p.front(), kT0);  // the first cycle at once
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_EQ(p[i] - p[i - 1], 20 * kMs) << i;
}

TEST(StateDecimator, PicksEveryTenthCycleOfA2msLoopAt50Hz) {
  StateDecimator d(50.0);
  const std::vector<hal::Nanos> p = picked(d, 5'000, 2 * kMs);
  ASSERT_EQ(p.size(), 500u);
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_EQ(p[i] - p[i - 1], 20 * kMs) << i;
}

TEST(StateDecimator, KeepsTheRateOverJitteredStamps) {
  // +-0.3 ms on every stamp: a pick may come a cycle late, the next one is not later for it.
  StateDecimator d(40.0);
  const std::vector<hal::Nanos> p =
      picked(d, 20'000, kMs, [](int k) { return (k * 7919 % 601 - 300) * 1000; });
  EXPECT_NEAR(static_cast<double>(p.size()), 20.0 * 40.0, 1.0);
  for (std::size_t i = 1; i < p.size(); ++i) {
    EXPECT_GE(p[i] - p[i - 1], 25 * kMs - 2 * kMs) << i;
    EXPECT_LE(p[i] - p[i - 1], 25 * kMs + 2 * kMs) << i;
  }
}

TEST(StateDecimator, RestartsAfterAGapWithoutABurst) {
  // Rows lost for 0.1 s (the ring dropped them, the loop stalled): the first cycle after the gap
  // is picked, then one every 20 ms from it, never two close together to catch up.
  StateDecimator d(50.0);
  std::vector<hal::Nanos> p;
  for (int k = 0; k < 2'000; ++k) {
    if (k >= 505 && k < 605) continue;  // 100 cycles missing
    const hal::Nanos stamp = kT0 + k * kMs;
    if (d.take(stamp)) p.push_back(stamp);
  }
  const auto after = std::find(p.begin(), p.end(), kT0 + 605 * kMs);
  ASSERT_NE(after, p.end());
  EXPECT_EQ(*(after + 1) - *after, 20 * kMs);
  for (std::size_t i = 1; i < p.size(); ++i) EXPECT_GE(p[i] - p[i - 1], 20 * kMs) << i;
}

TEST(StateDecimator, RestartsWhenTheClockStepsBack) {
  StateDecimator d(50.0);
  EXPECT_TRUE(d.take(kT0));
  EXPECT_FALSE(d.take(kT0 + 10 * kMs));
  EXPECT_TRUE(d.take(kT0 - 1'000 * kMs));  // a second back: picked, the schedule starts there
  EXPECT_FALSE(d.take(kT0 - 990 * kMs));
  EXPECT_TRUE(d.take(kT0 - 980 * kMs));
}

TEST(StateDecimator, PicksEveryCycleAboveTheLoopRate) {
  StateDecimator d(2000.0);
  EXPECT_EQ(picked(d, 1'000, kMs).size(), 1'000u);
}

TEST(StateDecimator, PicksNothingWhenOff) {
  StateDecimator d(0.0);
  EXPECT_EQ(d.period_ns(), 0);
  EXPECT_TRUE(picked(d, 1'000, kMs).empty());
}

}  // namespace
}  // namespace juggler::dds
