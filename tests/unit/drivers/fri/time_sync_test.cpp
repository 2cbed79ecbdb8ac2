#include "juggler/fri/time_sync.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

namespace juggler::fri {
namespace {

// Robot clock at 1 kHz; host = robot * (1 + drift) + offset, plus a positive transport delay.
TEST(TimeSync, TracksOffsetAndDriftWithinTheMinimumDelay) {
  TimeSync sync;
  std::mt19937 rng(7);
  std::exponential_distribution<double> extra_delay_us(1.0 / 200.0);  // mean 200 us
  const double drift = 50e-6;                                          // 50 ppm
  const hal::Nanos offset = 3'000'000'000;
  const hal::Nanos min_delay = 40'000;
  hal::Nanos worst_late = 0;
  for (int k = 0; k < 20'000; ++k) {  // 20 s
    const hal::Nanos robot = 1'000'000'000 + static_cast<hal::Nanos>(k) * 1'000'000;
    const auto true_host = static_cast<hal::Nanos>(static_cast<double>(robot) * (1 + drift)) + offset;
    const hal::Nanos recv =
        true_host + min_delay + static_cast<hal::Nanos>(extra_delay_us(rng) * 1'000);
    const hal::Nanos mapped = sync.update(robot, recv);
    EXPECT_LE(mapped, recv);
    if (k > 2'000) {
      // After warm-up the mapped stamp is never before the true sample time and at most the
      // minimum delay plus a little after it.
      const hal::Nanos err = mapped - true_host;
      EXPECT_GE(err, 0) << k;
      worst_late = std::max(worst_late, err);
    }
  }
  EXPECT_LT(worst_late, min_delay + 60'000);
  EXPECT_NEAR(sync.drift(), drift, 20e-6);
}

TEST(TimeSync, IgnoresStampsGoingBackwards) {
  TimeSync sync;
  sync.update(10'000'000, 20'000'000);
  sync.update(11'000'000, 21'000'000);
  const hal::Nanos off = sync.offset_ns();
  const hal::Nanos mapped = sync.update(5'000'000, 22'000'000);
  EXPECT_EQ(sync.backwards(), 1u);
  EXPECT_EQ(sync.offset_ns(), off);
  EXPECT_EQ(mapped, 5'000'000 + off);
}

}  // namespace
}  // namespace juggler::fri
