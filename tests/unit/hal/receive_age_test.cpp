// Kernel receive stamps as ages (hal/receive_age.hpp): inside the bound, negative, too old, and
// a realtime clock step between the kernel's stamp and our reading.
#include "juggler/hal/receive_age.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <ctime>

namespace juggler::hal {
namespace {

constexpr Nanos kMs = 1'000'000;
// A realtime reading of 2026 (ns since the epoch): far from 0, as the kernel gives it.
constexpr Nanos kNow = 1'780'000'000 * kNanosPerSecond + 123'456'789;

TEST(StampAge, AnAgeInsideTheBoundIsTheDifferenceOfTheTwoReadings) {
  const StampAge a = stamp_age(kNow - 3 * kMs, kNow, 4 * kMs);
  EXPECT_FALSE(a.discarded);
  EXPECT_EQ(a.age_ns, 3 * kMs);
  EXPECT_EQ(stamp_age(kNow, kNow, 4 * kMs).age_ns, 0);  // received this very moment
  EXPECT_FALSE(stamp_age(kNow, kNow, 4 * kMs).discarded);
  EXPECT_EQ(stamp_age(kNow - 4 * kMs, kNow, 4 * kMs).age_ns, 4 * kMs);  // the bound itself
}

TEST(StampAge, ANegativeAgeIsDiscardedAsZero) {
  const StampAge a = stamp_age(kNow + 1, kNow, 4 * kMs);
  EXPECT_TRUE(a.discarded);
  EXPECT_EQ(a.age_ns, 0);
}

TEST(StampAge, AnAgeAboveTheBoundIsDiscardedAsZero) {
  const StampAge a = stamp_age(kNow - 4 * kMs - 1, kNow, 4 * kMs);
  EXPECT_TRUE(a.discarded);
  EXPECT_EQ(a.age_ns, 0);
}

TEST(StampAge, ExtremeStampsDoNotOverflow) {
  EXPECT_TRUE(stamp_age(INT64_MIN, INT64_MAX, 4 * kMs).discarded);
  EXPECT_TRUE(stamp_age(INT64_MAX, INT64_MIN, 4 * kMs).discarded);
  EXPECT_EQ(timespec_ns(timespec{1, 5}), kNanosPerSecond + 5);
  const timespec huge{static_cast<time_t>(INT64_MAX / 2), 0};
  EXPECT_EQ(timespec_ns(huge), INT64_MAX);
}

TEST(KernelStampAge, CountsEachDiscardedStampAndKeepsTheGoodOnes) {
  KernelStampAge ages(4 * kMs);
  EXPECT_EQ(ages.judge(kNow - 2 * kMs, kNow), 2 * kMs);
  EXPECT_EQ(ages.judge(kNow - 5 * kMs, kNow), 0);  // 5 ms > 4 ms: counts as received now
  EXPECT_EQ(ages.judge(kNow + kMs, kNow), 0);      // from the future
  EXPECT_EQ(ages.judge(kNow - kMs, kNow), kMs);
  EXPECT_EQ(ages.discarded(), 2u);
  ages.set_max_age(10 * kMs);
  EXPECT_EQ(ages.max_age(), 10 * kMs);
  EXPECT_EQ(ages.judge(kNow - 5 * kMs, kNow), 5 * kMs);
  EXPECT_EQ(ages.discarded(), 2u);
}

TEST(KernelStampAge, ARealtimeClockStepBetweenStampAndReadingIsDiscardedNotBelieved) {
  KernelStampAge ages(4 * kMs);
  // The datagram arrived 1 ms before our reading, but the realtime clock was stepped in between:
  // forward by an hour (NTP catching up) the age would read 1 h; back by a second, -999 ms.
  const Nanos stamp = kNow - kMs;
  EXPECT_EQ(ages.judge(stamp, kNow + 3600 * kNanosPerSecond), 0);
  EXPECT_EQ(ages.judge(stamp, kNow - kNanosPerSecond), 0);
  EXPECT_EQ(ages.discarded(), 2u);
  // A step smaller than the bound cannot be told from a real age; it is bounded by it.
  const Nanos small = ages.judge(stamp, kNow + 2 * kMs);
  EXPECT_EQ(small, 3 * kMs);
  EXPECT_LE(small, ages.max_age());
  // Both readings after the step: the step cancels out.
  const Nanos stepped = 3600 * kNanosPerSecond;
  EXPECT_EQ(ages.judge(stamp + stepped, kNow + stepped), kMs);
}

TEST(KernelStampAge, AgeOfReadsTheRealtimeClock) {
  KernelStampAge ages(kNanosPerSecond);
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  const Nanos age = ages.age_of(now);  // a stamp taken just now
  EXPECT_GE(age, 0);
  EXPECT_LT(age, kNanosPerSecond);
  EXPECT_EQ(ages.discarded(), 0u);
  timespec later = now;
  later.tv_sec += 10;  // a stamp from the future
  EXPECT_EQ(ages.age_of(later), 0);
  EXPECT_EQ(ages.discarded(), 1u);
}

}  // namespace
}  // namespace juggler::hal
