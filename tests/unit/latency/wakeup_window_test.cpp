// juggler-latency's bookkeeping: one sample per wake-up, superseded datagrams counted as
// overruns, never-seen ones at the end, the figures' rank rule and the cyclictest histogram.
#include "wakeup.hpp"

#include <gtest/gtest.h>

#include <string>

namespace juggler::latency {
namespace {

constexpr hal::Nanos kPeriod = 1'000'000;

WakeupResult sized(std::uint64_t expected) {
  WakeupResult r;
  r.expected = expected;
  r.latency_ns.resize(expected);
  r.index.resize(expected);
  return r;
}

TEST(WakeupWindow, OpensAfterTheWarmupAndClosesOnItsLastDatagram) {
  WakeupResult r = sized(3);
  WakeupWindow w(r, kPeriod, 2);
  EXPECT_TRUE(w.add(7, 7, 900'000));  // warm-up: not counted
  EXPECT_TRUE(w.add(8, 8, 900'000));  // the window opens at 9
  EXPECT_TRUE(w.add(9, 9, 10'000));
  EXPECT_TRUE(w.add(10, 10, 20'000));
  EXPECT_FALSE(w.add(11, 11, 30'000)) << "the third of three completes it";
  w.finish();
  ASSERT_EQ(r.latency_ns.size(), 3u);
  EXPECT_EQ(r.latency_ns[0], 10'000);
  EXPECT_EQ(r.index[2], 2u);
  EXPECT_EQ(r.overruns(), 0u);
  EXPECT_EQ(r.never_delivered, 0u);
}

TEST(WakeupWindow, AWakeUpThatFindsNewerStatesIsOneSampleAndTheRestAreOverruns) {
  WakeupResult r = sized(10);
  WakeupWindow w(r, kPeriod, 1);
  EXPECT_TRUE(w.add(0, 0, 1));      // warm-up; the window opens at 1
  EXPECT_TRUE(w.add(1, 1, 5'000));  // on time
  // The loop should have woken for 2 and woke after 5 had arrived: one sample timed from 2,
  // 2, 3 and 4 superseded (never answered).
  EXPECT_TRUE(w.add(2, 5, 3'200'000));
  EXPECT_TRUE(w.add(6, 6, 1'500'000));  // alone and more than a period late
  w.finish();
  EXPECT_EQ(r.latency_ns.size(), 3u);
  EXPECT_EQ(r.latency_ns[1], 3'200'000);
  EXPECT_EQ(r.index[1], 1u);
  EXPECT_EQ(r.superseded, 3u);
  EXPECT_EQ(r.above_period, 1u) << "the lone late one; the one that superseded states counts them";
  EXPECT_EQ(r.never_delivered, 10u - 3u - 3u) << "7 to 10 never came";
  EXPECT_EQ(r.overruns(), 3u + 1u + 4u);
  EXPECT_EQ(r.latency_ns.size() + r.superseded + r.never_delivered, r.expected);
}

TEST(WakeupWindow, SupersededBeyondTheWindowAreNotCounted) {
  WakeupResult r = sized(4);
  WakeupWindow w(r, kPeriod, 1);
  EXPECT_TRUE(w.add(0, 0, 1));
  EXPECT_TRUE(w.add(1, 1, 1));
  EXPECT_FALSE(w.add(2, 9, 8'000'000)) << "a wake-up past the window's end completes it";
  w.finish();
  EXPECT_EQ(r.superseded, 2u) << "2 and 3 of the window, not 4 to 8";
  EXPECT_EQ(r.never_delivered, 0u);
  EXPECT_FALSE(w.add(10, 10, 1)) << "nothing after the window";
}

TEST(LatencyFigures, QuantilesAtTheHistogramsRankRule) {
  std::vector<std::int64_t> ns;
  for (int i = 1000; i >= 1; --i) ns.push_back(i * 1000);  // 1..1000 us, descending
  const LatencyFigures f = figures_of(ns);
  EXPECT_EQ(f.samples, 1000u);
  EXPECT_DOUBLE_EQ(f.min_us, 1.0);
  EXPECT_DOUBLE_EQ(f.median_us, 500.0);  // rank floor(0.5 * 999) = 499: the 500th
  EXPECT_DOUBLE_EQ(f.p99_us, 990.0);
  EXPECT_DOUBLE_EQ(f.p999_us, 999.0);
  EXPECT_DOUBLE_EQ(f.max_us, 1000.0);
  EXPECT_DOUBLE_EQ(f.mean_us, 500.5);
  EXPECT_EQ(figures_of({}).samples, 0u);
}

TEST(CyclictestHistogram, BucketsTruncatedToTheMicrosecondAndOverflowsListed) {
  WakeupResult r;
  r.latency_ns = {1'999, 2'000, 2'999, 7'500};
  r.index = {0, 1, 2, 3};
  const std::string h = cyclictest_histogram(r, 5);
  EXPECT_EQ(h,
            "# Histogram\n"
            "000000 000000\n"
            "000001 000001\n"
            "000002 000002\n"
            "000003 000000\n"
            "000004 000000\n"
            "# Total: 000000003\n"
            "# Min Latencies: 00001\n"
            "# Avg Latencies: 00003\n"
            "# Max Latencies: 00007\n"
            "# Histogram Overflows: 00001\n"
            "# Histogram Overflow at cycle number:\n"
            "# Thread 0: 00003\n");
}

}  // namespace
}  // namespace juggler::latency
