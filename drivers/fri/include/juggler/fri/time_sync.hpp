#pragma once
// Maps the controller's timestamps onto the HAL clock: host = robot + offset, with the offset
// tracked as the lower envelope of (receive time - robot stamp), because transport delay only
// ever adds. A sample below the estimate pulls it down at once; one above raises it slowly
// (rise_per_s), which follows a clock drift of up to that rate. The drift itself is estimated from
// the offset's change over a long baseline, for diagnostics.
//
// Our own design (drake-iiwa-driver also filters the host-robot offset; its code was not read).
// Loop thread only; noexcept, no heap.
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::fri {

struct TimeSyncParams {
  /// How fast the estimate may rise (s of offset per s): above any plausible drift (100 ppm) so
  /// the estimate is never left behind, small enough that a delayed packet barely moves it.
  double rise_per_s = 200e-6;
  /// Baseline for the drift estimate (s).
  double drift_baseline_s = 2.0;
};

class TimeSync {
 public:
  explicit TimeSync(TimeSyncParams params = {}) noexcept : params_(params) {}

  /// Feeds one message: its robot stamp and the HAL time it was received (both ns).
  /// Returns the robot stamp mapped onto the HAL clock (never later than `receive_ns`).
  hal::Nanos update(hal::Nanos robot_ns, hal::Nanos receive_ns) noexcept;

  /// Maps a robot stamp with the current estimate (no update).
  [[nodiscard]] hal::Nanos to_host(hal::Nanos robot_ns) const noexcept { return robot_ns + offset_ns_; }
  [[nodiscard]] bool valid() const noexcept { return have_; }
  [[nodiscard]] hal::Nanos offset_ns() const noexcept { return offset_ns_; }
  /// Estimated drift of the host clock against the robot's (s per s); 0 until one baseline passed.
  [[nodiscard]] double drift() const noexcept { return drift_; }
  /// Robot stamps that went backwards (ignored for the estimate).
  [[nodiscard]] std::uint64_t backwards() const noexcept { return backwards_; }
  void reset() noexcept { *this = TimeSync(params_); }

 private:
  TimeSyncParams params_;
  bool have_ = false;
  hal::Nanos offset_ns_ = 0;
  hal::Nanos last_robot_ns_ = 0;
  hal::Nanos base_robot_ns_ = 0;
  hal::Nanos base_offset_ns_ = 0;
  double drift_ = 0.0;
  std::uint64_t backwards_ = 0;
};

}  // namespace juggler::fri
