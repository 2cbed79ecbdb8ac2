// The real-time pacer against the real monotonic clock. Only lower bounds on time are asserted
// (never faster than real time), which hold however loaded the machine is.
#include "emulator/rt_pacer.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace juggler::emu {
namespace {

constexpr hal::Nanos kPeriodNs = 1'000'000;

TEST(RealTimePacer, NeverRunsFasterThanRealTime) {
  RealTimePacer pacer(kPeriodNs);
  const hal::Nanos t0 = pacer.start();
  hal::Nanos last = t0;
  for (int k = 1; k <= 50; ++k) {
    const hal::Nanos deadline = pacer.wait();
    EXPECT_GT(deadline, last);
    EXPECT_EQ((deadline - t0) % kPeriodNs, 0);  // always on the schedule
    EXPECT_GE(monotonic_now_ns(), deadline);    // woke at or after it
    last = deadline;
  }
  const PacerStats& s = pacer.stats();
  EXPECT_EQ(s.periods, 50u);
  // However many were missed, executed + missed deadlines cover the elapsed time.
  EXPECT_GE(monotonic_now_ns() - t0, static_cast<hal::Nanos>(s.periods + s.missed) * kPeriodNs);
  EXPECT_GE(s.late_max_ns, 0);
}

TEST(RealTimePacer, SkipsAndCountsMissedPeriodsInsteadOfCatchingUp) {
  RealTimePacer pacer(kPeriodNs);
  const hal::Nanos t0 = pacer.start();
  (void)pacer.wait();
  // Stall for ten and a half periods.
  sleep_until_ns(t0 + kPeriodNs + 10 * kPeriodNs + kPeriodNs / 2);
  const hal::Nanos deadline = pacer.wait();
  EXPECT_GE(pacer.stats().missed, 9u);
  EXPECT_GE(deadline, t0 + 10 * kPeriodNs);
  // The next deadline lies ahead: the loop is back on schedule, not replaying the missed ones.
  const hal::Nanos next = pacer.wait();
  EXPECT_GT(next, deadline);
  EXPECT_EQ((next - t0) % kPeriodNs, 0);
  EXPECT_GE(monotonic_now_ns(), next);
}

TEST(RealTimePacer, RejectsANonPositivePeriod) {
  EXPECT_THROW(RealTimePacer(0), std::invalid_argument);
}

}  // namespace
}  // namespace juggler::emu
