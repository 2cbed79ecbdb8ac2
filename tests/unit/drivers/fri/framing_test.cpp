#include "juggler/fri/framing.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "juggler/hal/latency_histogram.hpp"

namespace juggler::fri {
namespace {

TEST(FriFraming, Crc32MatchesZlibCheckValue) {
  const char* text = "123456789";
  std::array<std::uint8_t, 9> b{};
  std::memcpy(b.data(), text, 9);
  EXPECT_EQ(crc32(b), 0xCBF43926u);
}

TEST(FriFraming, Fri1IsTheBareMessage) {
  std::array<std::uint8_t, 3> d{1, 2, 3};
  const Unframed u = unframe(Framing::kFri1Bare, d);
  EXPECT_EQ(u.reject, Reject::kNone);
  EXPECT_EQ(u.message.size(), 3u);
  EXPECT_EQ(unframe(Framing::kFri1Bare, std::span<const std::uint8_t>()).reject, Reject::kTooShort);
}

TEST(FriFraming, Fri2LengthAndCrcRoundTripAndRejectCorruption) {
  std::array<std::uint8_t, 64> d{};
  auto region = message_region(Framing::kFri2LengthCrc, d);
  ASSERT_EQ(region.size(), 56u);
  for (std::size_t i = 0; i < 10; ++i) region[i] = static_cast<std::uint8_t>(i * 7);
  const std::size_t n = frame(Framing::kFri2LengthCrc, d, 10);
  ASSERT_EQ(n, 18u);
  EXPECT_EQ(d[0], 10);
  const auto ok = unframe(Framing::kFri2LengthCrc, std::span<const std::uint8_t>(d.data(), n));
  ASSERT_EQ(ok.reject, Reject::kNone);
  EXPECT_EQ(ok.message.size(), 10u);
  EXPECT_EQ(ok.message[3], 21);
  d[5] ^= 0x01;
  EXPECT_EQ(unframe(Framing::kFri2LengthCrc, std::span<const std::uint8_t>(d.data(), n)).reject,
            Reject::kFraming);
  d[5] ^= 0x01;
  EXPECT_EQ(unframe(Framing::kFri2LengthCrc, std::span<const std::uint8_t>(d.data(), n - 1)).reject,
            Reject::kFraming);
  EXPECT_EQ(unframe(Framing::kFri2LengthCrc, std::span<const std::uint8_t>(d.data(), 8)).reject,
            Reject::kTooShort);
}

TEST(LatencyHistogram, ReportsMedianP99AndMaxFromBins) {
  hal::LatencyHistogram h;
  EXPECT_EQ(h.median_ns(), 0);
  for (int i = 1; i <= 100; ++i) h.add(i * 1'000);  // 1..100 us
  h.add(5'000'000);                                 // one 5 ms outlier
  EXPECT_EQ(h.count(), 101u);
  EXPECT_EQ(h.median_ns(), 52'000);  // bin [51, 52) us, upper edge
  EXPECT_EQ(h.p99_ns(), 101'000);
  EXPECT_EQ(h.max_ns(), 5'000'000);
  h.add(1'000'000'000);  // overflow bin reports the max
  EXPECT_EQ(h.quantile_ns(1.0), 1'000'000'000);
}

}  // namespace
}  // namespace juggler::fri
