#pragma once
// Maps the controller's timestamps onto the HAL clock: host = robot + offset, with the offset
// tracked as the lower envelope of the samples (receive time - robot stamp), because transport
// delay only ever adds, and made robust to stamps that are simply wrong.
//
// Each message's sample is judged against the estimate first:
//  - consistent: the robot stamp went forward and the sample is at most `outlier_gate_s` below
//    the estimate. A lower sample pulls the estimate down at once (a faster message: the true
//    offset is at most this; the step per update is bounded by the gate), a higher one raises it
//    by at most `rise_per_s` of the elapsed receive time, which follows a clock drift of up to
//    that rate without letting one delayed message pull the stamps late. A sample above the
//    estimate by any amount is consistent: it is a late message, mapped exactly.
//  - an outlier: more than the gate below the estimate (a stamp ahead of the robot's clock), or a
//    robot stamp that did not go forward (behind, or a repeat). It does not touch the estimate;
//    its message is mapped as received with the transport delay of the last consistent one
//    (receive - that delay), since its own stamp cannot be believed. Counted in outliers().
//  - a clock step: `step_confirm_messages` outliers in a row that agree with each other (each one
//    consistent, by the rule above, with the lowest sample of the run so far, and stamps going
//    forward within the run) are the robot's clock re-set, not noise: the estimate is re-based on
//    the lowest of them (counted in steps()). A step down (stamps jumping ahead) shows as samples
//    below the gate; a step up only as stamps going backwards, and the forward-going late
//    messages that follow such a start join its run. So a burst of fewer wrong stamps is
//    rejected whole, a genuine step is adopted after that many messages, and until then its
//    messages are mapped by their receive times, which stay right across the step.
// A step smaller than the gate is not an outlier: downwards it is taken at once, upwards it is
// followed at rise_per_s (at most gate / rise_per_s: 2.5 s with the defaults).
//
// The drift is estimated from the offset's change over a long baseline, for diagnostics.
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
  /// A sample more than this below the estimate is an outlier (s): below a period (1 ms is the
  /// shortest FRI send period), so no single wrong stamp moves the mapped stamps by a period.
  double outlier_gate_s = 0.5e-3;
  /// Outliers in a row, agreeing with each other, that are taken as a step of the robot's clock
  /// (a burst of fewer is rejected). 16 messages: 16 ms at a 1 ms send period, 32 ms at 2 ms.
  /// 0 or 1: every outlier is taken as a step at once (no rejection).
  std::uint32_t step_confirm_messages = 16;
};

class TimeSync {
 public:
  explicit TimeSync(TimeSyncParams params = {}) noexcept : params_(params) {}

  /// Feeds one message: its robot stamp and the HAL time it was received (both ns).
  /// Returns the robot stamp mapped onto the HAL clock (never later than `receive_ns`); for an
  /// outlier, `receive_ns` minus the transport delay of the last consistent message.
  hal::Nanos update(hal::Nanos robot_ns, hal::Nanos receive_ns) noexcept;

  /// Maps a robot stamp with the current estimate (no update).
  [[nodiscard]] hal::Nanos to_host(hal::Nanos robot_ns) const noexcept {
    return robot_ns + offset_ns_;
  }
  [[nodiscard]] bool valid() const noexcept { return have_; }
  [[nodiscard]] hal::Nanos offset_ns() const noexcept { return offset_ns_; }
  /// Estimated drift of the host clock against the robot's (s per s); 0 until one baseline passed.
  [[nodiscard]] double drift() const noexcept { return drift_; }
  /// Robot stamps that did not go forward (each is also an outlier).
  [[nodiscard]] std::uint64_t backwards() const noexcept { return backwards_; }
  /// Messages whose stamp was rejected as an outlier (not used for the estimate; mapped by their
  /// receive time). The messages that confirm a clock step are counted here too.
  [[nodiscard]] std::uint64_t outliers() const noexcept { return outliers_; }
  /// Steps of the robot's clock adopted (each after `step_confirm_messages` outliers).
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  void reset() noexcept { *this = TimeSync(params_); }

 private:
  /// Re-bases the estimate on `offset_ns` at this message (the first one, or a clock step).
  void adopt(hal::Nanos robot_ns, hal::Nanos receive_ns, hal::Nanos offset_ns) noexcept;

  TimeSyncParams params_;
  bool have_ = false;
  hal::Nanos offset_ns_ = 0;
  hal::Nanos last_robot_ns_ = 0;    ///< of the last consistent message
  hal::Nanos last_receive_ns_ = 0;  ///< of the last consistent message
  hal::Nanos last_delay_ns_ = 0;    ///< its receive time minus its mapped stamp (>= 0)
  hal::Nanos base_robot_ns_ = 0;
  hal::Nanos base_offset_ns_ = 0;
  double drift_ = 0.0;
  std::uint64_t backwards_ = 0;
  std::uint64_t outliers_ = 0;
  std::uint64_t steps_ = 0;
  // The current run of outliers that agree with each other: a clock step in the making.
  std::uint32_t run_count_ = 0;
  bool run_high_ = false;   ///< the run began with a robot stamp going backwards
  hal::Nanos run_min_ = 0;  ///< lowest sample of the run: its candidate offset
  hal::Nanos run_last_robot_ns_ = 0;
};

}  // namespace juggler::fri
