// The injected FAIR window of the FRI link (faults.fri.fair_at_s / fair_s).
#include "emulator/quality_fault.hpp"

#include <gtest/gtest.h>

namespace juggler::emu {
namespace {

TEST(QualityFault, NoWindowByDefault) {
  const QualityFaultParams p;
  for (const double t : {0.0, 1.0, 1e5}) EXPECT_FALSE(in_fair_window(p, hal::to_nanos(t)));
}

TEST(QualityFault, FairFromItsStartForItsLength) {
  const QualityFaultParams p{2.0, 0.5};
  EXPECT_FALSE(in_fair_window(p, hal::to_nanos(1.999)));
  EXPECT_TRUE(in_fair_window(p, hal::to_nanos(2.0)));
  EXPECT_TRUE(in_fair_window(p, hal::to_nanos(2.499)));
  EXPECT_FALSE(in_fair_window(p, hal::to_nanos(2.5)));
}

TEST(QualityFault, AWindowOfZeroLengthIsNone) {
  EXPECT_FALSE(in_fair_window(QualityFaultParams{1.0, 0.0}, hal::to_nanos(1.0)));
  EXPECT_FALSE(in_fair_window(QualityFaultParams{-1.0, 5.0}, hal::to_nanos(1.0)));
}

}  // namespace
}  // namespace juggler::emu
