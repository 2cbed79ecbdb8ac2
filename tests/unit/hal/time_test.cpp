// The HAL clock's unit conversions: the one place a time changes unit.
#include <gtest/gtest.h>

#include "juggler/hal/types.hpp"

namespace juggler::hal {
namespace {

TEST(HalTime, SecondsAndNanosConvertBothWaysRoundingToTheNearestNanosecond) {
  EXPECT_EQ(to_nanos(0.001), 1'000'000);
  EXPECT_EQ(to_nanos(1.5e-9), 2);
  EXPECT_EQ(to_nanos(-1.5e-9), -2);
  EXPECT_DOUBLE_EQ(to_seconds(2'500'000'000), 2.5);
  EXPECT_EQ(to_nanos(to_seconds(123'456'789)), 123'456'789);
}

TEST(HalTime, MillisAndMicrosAreForReports) {
  EXPECT_DOUBLE_EQ(to_millis(1'500'000), 1.5);
  EXPECT_DOUBLE_EQ(to_micros(1'500), 1.5);
  EXPECT_DOUBLE_EQ(to_micros(kNanosPerSecond), 1e6);
  // The same arithmetic as the hand-written form it replaces, so reported figures do not move.
  EXPECT_EQ(to_micros(987'654'321), static_cast<double>(987'654'321) * 1e-3);
  EXPECT_EQ(to_millis(987'654'321), static_cast<double>(987'654'321) * 1e-6);
}

}  // namespace
}  // namespace juggler::hal
