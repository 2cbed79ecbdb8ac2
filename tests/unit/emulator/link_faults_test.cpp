// The FRI link impairment layer: its statistics and its timing, with fixed seeds.
#include "emulator/link_faults.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace juggler::emu {
namespace {

constexpr hal::Nanos kPeriodNs = 1'000'000;

struct Received {
  hal::Nanos at_ns;
  std::uint32_t id;
  std::vector<std::uint8_t> bytes;
};

std::array<std::uint8_t, 64> datagram(std::uint32_t id) {
  std::array<std::uint8_t, 64> d{};
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(i * 7 + 3);
  std::memcpy(d.data(), &id, sizeof id);
  return d;
}

/// Sends `n` datagrams one per period through `link`, releasing every period (plus a tail to
/// flush delayed ones), and records what came out when.
std::vector<Received> run(LinkImpairment& link, std::uint32_t n) {
  std::vector<Received> out;
  auto sink_at = [&out](hal::Nanos t) {
    return [&out, t](std::span<const std::uint8_t> d) {
      Received r{t, 0, {d.begin(), d.end()}};
      std::memcpy(&r.id, d.data(), sizeof r.id);
      out.push_back(std::move(r));
    };
  };
  for (std::uint32_t k = 0; k < n + 2000; ++k) {
    const hal::Nanos t = static_cast<hal::Nanos>(k) * kPeriodNs;
    if (k < n) {
      const auto d = datagram(k);
      link.submit(d, t);
    }
    (void)link.release(t, sink_at(t));
  }
  return out;
}

TEST(LinkImpairment, TransparentByDefaultDeliversEverythingAtOnceInOrder) {
  LinkImpairment link({}, 1);
  EXPECT_TRUE(link.transparent());
  const auto got = run(link, 1000);
  ASSERT_EQ(got.size(), 1000u);
  for (std::uint32_t k = 0; k < 1000; ++k) {
    EXPECT_EQ(got[k].id, k);
    EXPECT_EQ(got[k].at_ns, static_cast<hal::Nanos>(k) * kPeriodNs);
    EXPECT_EQ(got[k].bytes.size(), 64u);
  }
}

TEST(LinkImpairment, RandomLossMatchesItsProbability) {
  LinkFaultParams p;
  p.drop_probability = 0.05;
  LinkImpairment link(p, 7);
  const auto got = run(link, 100'000);
  const double loss = 1.0 - static_cast<double>(got.size()) / 100'000.0;
  EXPECT_NEAR(loss, 0.05, 0.004);  // 3 sigma is about 0.002
  EXPECT_EQ(link.stats().dropped_random, 100'000u - got.size());
  EXPECT_EQ(link.stats().dropped_burst, 0u);
}

TEST(LinkImpairment, BurstsHaveTheirMeanLengthAndRate) {
  LinkFaultParams p;
  p.burst_probability = 0.002;
  p.burst_length = 20.0;
  LinkImpairment link(p, 11);
  const std::uint32_t n = 200'000;
  const auto got = run(link, n);
  // Lengths of the runs of consecutive lost ids.
  std::vector<std::uint32_t> runs;
  std::uint32_t expect = 0;
  for (const Received& r : got) {
    if (r.id != expect) runs.push_back(r.id - expect);
    expect = r.id + 1;
  }
  ASSERT_GT(runs.size(), 200u);
  double mean = 0.0;
  for (std::uint32_t len : runs) mean += len;
  mean /= static_cast<double>(runs.size());
  EXPECT_NEAR(mean, 20.0, 2.5);
  // A burst may begin right after one ends, and the two then read as one run.
  EXPECT_LE(runs.size(), link.stats().bursts);
  EXPECT_GE(runs.size(), link.stats().bursts * 95 / 100);
  // Stationary loss of a Gilbert-Elliott chain with loss 1 in the bad state:
  // pi_bad = b / (b + 1/L) where b enters a burst from a delivered datagram.
  const double loss = 1.0 - static_cast<double>(got.size()) / n;
  const double b = 0.002, exit = 1.0 / 20.0;
  EXPECT_NEAR(loss, b / (b + exit), 0.01);
}

TEST(LinkImpairment, DelayAndJitterStayInsideTheirWindow) {
  LinkFaultParams p;
  p.delay_s = 0.003;
  p.jitter_s = 0.002;
  LinkImpairment link(p, 3);
  const std::uint32_t n = 5000;
  std::vector<Received> out;
  hal::Nanos min_delay = 1LL << 60, max_delay = 0;
  double sum = 0.0;
  // Release at a fine 0.1 ms grain so the measured delay is accurate to it.
  constexpr hal::Nanos kGrain = 100'000;
  for (hal::Nanos t = 0; t < (n + 100) * kPeriodNs; t += kGrain) {
    if (t % kPeriodNs == 0 && t / kPeriodNs < n) {
      const auto d = datagram(static_cast<std::uint32_t>(t / kPeriodNs));
      link.submit(d, t);
    }
    (void)link.release(t, [&](std::span<const std::uint8_t> d) {
      std::uint32_t id = 0;
      std::memcpy(&id, d.data(), sizeof id);
      const hal::Nanos delay = t - static_cast<hal::Nanos>(id) * kPeriodNs;
      min_delay = std::min(min_delay, delay);
      max_delay = std::max(max_delay, delay);
      sum += static_cast<double>(delay);
      out.push_back({t, id, {}});
    });
  }
  ASSERT_EQ(out.size(), n);
  EXPECT_GE(min_delay, 3'000'000);
  EXPECT_LE(max_delay, 5'000'000 + kGrain);
  EXPECT_NEAR(sum / n, 4.0e6 + kGrain / 2.0, 0.1e6);
  // A 2 ms jitter on a 1 ms spacing reorders some datagrams.
  int inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) inversions += out[i].id < out[i - 1].id ? 1 : 0;
  EXPECT_GT(inversions, 100);
}

TEST(LinkImpairment, DuplicatesArriveTwiceBackToBack) {
  LinkFaultParams p;
  p.duplicate_probability = 0.1;
  LinkImpairment link(p, 5);
  const auto got = run(link, 10'000);
  int twice = 0;
  for (std::size_t i = 1; i < got.size(); ++i) {
    ASSERT_GE(got[i].id, got[i - 1].id);
    if (got[i].id == got[i - 1].id) {
      ++twice;
      EXPECT_EQ(got[i].bytes, got[i - 1].bytes);
    }
  }
  EXPECT_EQ(static_cast<std::uint64_t>(twice), link.stats().duplicated);
  EXPECT_NEAR(twice / 10'000.0, 0.1, 0.015);
}

TEST(LinkImpairment, ReorderedDatagramsAreOvertakenByLaterOnes) {
  LinkFaultParams p;
  p.reorder_probability = 0.05;
  p.reorder_hold_s = 0.0025;  // two and a half periods
  LinkImpairment link(p, 9);
  const auto got = run(link, 10'000);
  ASSERT_EQ(got.size(), 10'000u);  // nothing lost
  std::uint64_t late = 0;
  for (const Received& r : got) {
    const hal::Nanos sent = static_cast<hal::Nanos>(r.id) * kPeriodNs;
    if (r.at_ns != sent) {
      EXPECT_EQ(r.at_ns, sent + 3 * kPeriodNs);  // released at the first period after the hold
      ++late;
    }
  }
  EXPECT_EQ(late, link.stats().reordered);
  EXPECT_NEAR(static_cast<double>(late) / 10'000.0, 0.05, 0.01);
}

TEST(LinkImpairment, CorruptionChangesExactlyOneByteOfTheCorruptedDatagrams) {
  LinkFaultParams p;
  p.corrupt_probability = 0.2;
  p.corrupt_bytes = 1;
  LinkImpairment link(p, 13);
  const auto got = run(link, 5000);
  ASSERT_EQ(got.size(), 5000u);  // nothing lost, nothing delayed: k-th out is k-th in
  int corrupted = 0;
  for (std::uint32_t k = 0; k < 5000; ++k) {
    const auto clean = datagram(k);
    ASSERT_EQ(got[k].bytes.size(), clean.size());
    int diff = 0;
    for (std::size_t i = 0; i < clean.size(); ++i) diff += clean[i] != got[k].bytes[i] ? 1 : 0;
    EXPECT_LE(diff, 1);
    corrupted += diff;
  }
  EXPECT_NEAR(corrupted / 5000.0, 0.2, 0.03);
  EXPECT_EQ(link.stats().corrupted, static_cast<std::uint64_t>(corrupted));
}

TEST(LinkImpairment, OutageLosesEverythingInItsWindowAndNothingElse) {
  LinkFaultParams p;
  p.outage_at_s = 0.5;
  p.outage_s = 0.030;
  p.delay_s = 0.002;  // datagrams sent just before the outage but due inside it are lost too
  LinkImpairment link(p, 1);
  const auto got = run(link, 1000);
  std::vector<bool> seen(1000, false);
  for (const Received& r : got) seen[r.id] = true;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    const hal::Nanos due = static_cast<hal::Nanos>(k + 2) * kPeriodNs;
    const bool lost = (k >= 500 && k < 530) || (due >= 500 * kPeriodNs && due < 530 * kPeriodNs);
    EXPECT_EQ(seen[k], !lost) << "datagram " << k;
  }
  EXPECT_EQ(link.stats().dropped_outage, 32u);
}

TEST(LinkImpairment, SameSeedSameFateOtherSeedOtherFate) {
  LinkFaultParams p;
  p.drop_probability = 0.1;
  p.jitter_s = 0.001;
  LinkImpairment a(p, 42), b(p, 42), c(p, 43);
  const auto ra = run(a, 2000), rb = run(b, 2000), rc = run(c, 2000);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].id, rb[i].id);
    EXPECT_EQ(ra[i].at_ns, rb[i].at_ns);
  }
  bool differs = ra.size() != rc.size();
  for (std::size_t i = 0; !differs && i < ra.size(); ++i) differs = ra[i].at_ns != rc[i].at_ns;
  EXPECT_TRUE(differs);
}

TEST(LinkImpairment, OverflowIsCountedNotFatal) {
  LinkFaultParams p;
  p.delay_s = 1.0;
  LinkImpairment link(p, 1);
  const auto d = datagram(0);
  for (std::size_t k = 0; k < LinkImpairment::kCapacity + 10; ++k) link.submit(d, 0);
  EXPECT_EQ(link.in_flight(), LinkImpairment::kCapacity);
  EXPECT_EQ(link.stats().dropped_overflow, 10u);
  EXPECT_EQ(link.next_release_ns(), 1'000'000'000);
}

TEST(LinkImpairment, RejectsBadParameters) {
  LinkFaultParams p;
  p.drop_probability = 1.5;
  EXPECT_THROW(LinkImpairment(p, 1), std::invalid_argument);
  p = {};
  p.burst_length = 0.5;
  EXPECT_THROW(LinkImpairment(p, 1), std::invalid_argument);
  p = {};
  p.jitter_s = -0.001;
  EXPECT_THROW(LinkImpairment(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace juggler::emu

namespace juggler::emu {
namespace {

TEST(LinkImpairment, InPlaceModeLosesAndCorruptsAtTheSameRates) {
  LinkFaultParams p;
  p.drop_probability = 0.05;
  p.corrupt_probability = 0.1;
  p.outage_at_s = 1.0;
  p.outage_s = 0.5;
  ASSERT_TRUE(LinkImpairment::supports_in_place(p));
  LinkImpairment link(p, 17);
  int passed = 0, corrupted = 0, passed_in_outage = 0;
  for (std::uint32_t k = 0; k < 20'000; ++k) {
    auto d = datagram(k);
    const auto clean = d;
    const hal::Nanos t = static_cast<hal::Nanos>(k) * kPeriodNs;
    if (link.pass_in_place(d, t)) {
      ++passed;
      corrupted += d != clean ? 1 : 0;
      passed_in_outage += (t >= 1'000'000'000 && t < 1'500'000'000) ? 1 : 0;
    }
  }
  EXPECT_EQ(passed_in_outage, 0);
  EXPECT_EQ(link.stats().dropped_outage, 500u);
  EXPECT_NEAR(passed / 19'500.0, 0.95, 0.01);
  EXPECT_NEAR(static_cast<double>(corrupted) / passed, 0.1, 0.015);
  EXPECT_EQ(link.stats().corrupted, static_cast<std::uint64_t>(corrupted));

  p.jitter_s = 0.001;
  EXPECT_FALSE(LinkImpairment::supports_in_place(p));
}

}  // namespace
}  // namespace juggler::emu
