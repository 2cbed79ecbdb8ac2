#pragma once
// The FRI send period in its three units, converted in one place: seconds in the config and the
// params (`send_period_s`), whole milliseconds on the wire (FRI's sendPeriod field,
// `MonitorMsg::send_period_ms`), nanoseconds on the HAL clock (`hal::Arm::period()`).
//
// Header-only; pure, noexcept, no allocation; any thread.
#include <cmath>
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::fri {

inline constexpr hal::Nanos kNanosPerMilli = 1'000'000;

/// `send_period_s` (s) on the HAL clock (ns) when it is a whole number of milliseconds in
/// 1-100 ms, as FRI's sendPeriod carries a period; 0 when it is not one.
[[nodiscard]] inline hal::Nanos send_period_ns(double send_period_s) noexcept {
  const double ms = send_period_s * 1e3;
  if (!(ms >= 1.0 - 1e-9 && ms <= 100.0 + 1e-9) || std::abs(ms - std::round(ms)) > 1e-6) return 0;
  return static_cast<hal::Nanos>(std::llround(ms)) * kNanosPerMilli;
}

/// The wire's sendPeriod (ms) on the HAL clock (ns).
[[nodiscard]] constexpr hal::Nanos wire_period_ns(std::uint32_t send_period_ms) noexcept {
  return static_cast<hal::Nanos>(send_period_ms) * kNanosPerMilli;
}

/// A whole-millisecond period (ns) as the wire's sendPeriod (ms).
[[nodiscard]] constexpr std::uint32_t wire_period_ms(hal::Nanos period_ns) noexcept {
  return static_cast<std::uint32_t>(period_ns / kNanosPerMilli);
}

}  // namespace juggler::fri
