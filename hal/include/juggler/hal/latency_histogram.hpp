#pragma once
// A fixed-storage latency histogram (no heap): median, p99 and max without keeping samples.
// Bins: 1 us up to 1 ms, 10 us up to 10 ms, 100 us up to 100 ms, then one overflow bin.
// Quantiles are reported as the upper edge of their bin. Not thread-safe: one writer, and readers
// on the same thread (or after the writer stopped).
#include <array>
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::hal {

class LatencyHistogram {
 public:
  static constexpr int kBins = 1000 + 900 + 900 + 1;

  /// Adds one sample (ns; negative counts as 0). Never blocks or allocates.
  void add(Nanos latency_ns) noexcept {
    const Nanos ns = latency_ns < 0 ? 0 : latency_ns;
    ++bins_[static_cast<std::size_t>(bin_of(ns))];
    ++count_;
    if (ns > max_ns_) max_ns_ = ns;
  }
  /// The q-quantile (0..1) in ns: upper edge of the bin holding it; 0 when empty.
  [[nodiscard]] Nanos quantile_ns(double q) const noexcept {
    if (count_ == 0) return 0;
    const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (int b = 0; b < kBins; ++b) {
      seen += bins_[static_cast<std::size_t>(b)];
      if (seen >= rank) return b == kBins - 1 ? max_ns_ : upper_edge_ns(b);
    }
    return max_ns_;
  }
  [[nodiscard]] Nanos median_ns() const noexcept { return quantile_ns(0.5); }
  [[nodiscard]] Nanos p99_ns() const noexcept { return quantile_ns(0.99); }
  [[nodiscard]] Nanos max_ns() const noexcept { return max_ns_; }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  void reset() noexcept { *this = LatencyHistogram{}; }

 private:
  static int bin_of(Nanos ns) noexcept {
    if (ns < 1'000'000) return static_cast<int>(ns / 1'000);
    if (ns < 10'000'000) return 1000 + static_cast<int>((ns - 1'000'000) / 10'000);
    if (ns < 100'000'000) return 1900 + static_cast<int>((ns - 10'000'000) / 100'000);
    return kBins - 1;
  }
  static Nanos upper_edge_ns(int b) noexcept {
    if (b < 1000) return static_cast<Nanos>(b + 1) * 1'000;
    if (b < 1900) return 1'000'000 + static_cast<Nanos>(b - 1000 + 1) * 10'000;
    return 10'000'000 + static_cast<Nanos>(b - 1900 + 1) * 100'000;
  }

  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  Nanos max_ns_ = 0;
};

}  // namespace juggler::hal
