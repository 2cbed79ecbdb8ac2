#pragma once
// The emulator's seeded random numbers: std::mt19937_64 with the draws written out, so a seed
// gives the same stream with every standard library (as sim::SimCamera does).
#include <cmath>
#include <cstdint>
#include <random>

namespace juggler::emu {

class Random {
 public:
  explicit Random(std::uint64_t seed) noexcept : rng_(seed) {}
  /// Uniform in [0, 1), 53 bits.
  [[nodiscard]] double uniform() noexcept { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  /// True with probability `p` (always draws one number, so the stream does not depend on p).
  [[nodiscard]] bool chance(double p) noexcept { return uniform() < p; }
  /// Uniform integer in [0, n), n > 0.
  [[nodiscard]] std::uint64_t below(std::uint64_t n) noexcept { return rng_() % n; }
  /// Standard normal (Box-Muller).
  [[nodiscard]] double gaussian() noexcept {
    constexpr double kTwoPi = 6.283185307179586476925;
    const double u1 = 1.0 - uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace juggler::emu
