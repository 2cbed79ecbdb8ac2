#pragma once
// The command-stream check: what a joint-position stream must keep, per robot period, for a robot
// that applies each command for one period T. The one definition of a valid stream at the HAL
// boundary, used by the core's last stage (core::CommandMonitor) and by every driver that
// substitutes a command of its own (the FRI client's holds), so that the stream the robot receives
// is judged by one piece of arithmetic wherever it is formed (docs/command-limits.md).
//
// With the robot's positions in its last two periods q[k-1], q[k-2] (the history), per joint:
//   position      q[k] inside [lo, hi], or, while outside, no further out than q[k-1] (a start
//                 beyond the band may only return);
//   velocity      |q[k] - q[k-1]| / T <= v_max;
//   acceleration  |q[k] - 2 q[k-1] + q[k-2]| / T^2 <= a_max;
//   finite        every value finite.
// A period in which the robot held is a repeated position: zero velocity. A command that fails is
// replaced by the braking step: each joint's velocity taken toward zero by at most a_max T.
//
// Header-only, noexcept, allocation-free; one instance per thread (the loop's).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "juggler/hal/fields.hpp"
#include "juggler/hal/vec.hpp"

namespace juggler::hal {

/// Per-joint limits of a stream (rad, rad/s, rad/s^2). The band [lo, hi] is the position limits
/// minus whatever margin the user of the check keeps.
struct StreamLimits {
  Vec7 lo_rad, hi_rad;
  Vec7 v_max_rad_s;
  Vec7 a_max_rad_s2;
};

enum StreamViolation : std::uint8_t {
  kStreamOk = 0,
  kStreamPosition = 1 << 0,
  kStreamVelocity = 1 << 1,
  kStreamAcceleration = 1 << 2,
  kStreamNonFinite = 1 << 3,
};

struct StreamCounters {
  std::uint64_t checked = 0;     ///< commands checked
  std::uint64_t violations = 0;  ///< commands that failed any check (and were replaced)
  std::uint64_t position = 0;    ///< ... by kind (one command may count in several)
  std::uint64_t velocity = 0;
  std::uint64_t acceleration = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t resets = 0;     ///< history restarts at rest (activation, CONNECTING)
  std::uint64_t rebased = 0;    ///< histories replaced by the robot's that differed from ours
  std::uint64_t braked = 0;     ///< braking steps sent in place of a command (a driver's holds)
  std::uint64_t unchecked = 0;  ///< commands recorded unchecked (session not commanding)
};

/// The counters two summaries report (not for the loop): what the checks found (the core's
/// monitor, `monitor_*`), and what a driver's wire monitor did about it (`fri_wire_*`). Each
/// calls `f(name, value)`; `resets` and `unchecked` are diagnostics, in neither.
template <class F>
void for_each_check_field(const StreamCounters& c, F&& f) {
  named_fields<"checked position velocity acceleration non_finite">(
      f, c.checked, c.position, c.velocity, c.acceleration, c.non_finite);
}
template <class F>
void for_each_wire_field(const StreamCounters& c, F&& f) {
  named_fields<"checked violations braked rebased">(f, c.checked, c.violations, c.braked,
                                                    c.rebased);
}

class StreamMonitor {
 public:
  // Rounding allowances: positions near 3 rad carry about 5e-16 rad of error, so a second
  // difference over T^2 (T >= 0.1 ms) carries under 3e-7 rad/s^2. Far below any limit.
  static constexpr double kRelative = 1e-9;
  static constexpr double kPosition_rad = 1e-9;
  static constexpr double kVelocity_rad_s = 1e-9;
  static constexpr double kAcceleration_rad_s2 = 1e-6;
  /// A history that differs from ours by more than this counts as re-based (rad).
  static constexpr double kRebaseTolerance_rad = 1e-9;

  StreamMonitor() noexcept = default;
  StreamMonitor(const StreamLimits& limits, double period_s) noexcept
      : limits_(limits), period_s_(period_s) {}

  /// Restarts the history: the robot at rest at `q_robot_rad`.
  void reset(const Vec7& q_robot_rad) noexcept {
    q1_ = q_robot_rad;
    q2_ = q_robot_rad;
    primed_ = true;
    ++counters_.resets;
  }
  /// Replaces the history by what the robot did: `q1` its commanded position in the last period,
  /// `q0` in the period before (equal when it held). Counted as re-based when it differs from the
  /// history the monitor had (a period the robot did not apply as sent).
  void rebase(const Vec7& q1, const Vec7& q0) noexcept {
    if (primed_ && (differs(q1, q1_) || differs(q0, q2_))) ++counters_.rebased;
    q1_ = q1;
    q2_ = q0;
    primed_ = true;
  }
  /// Appends `q_rad` without checking it (a command the robot does not act on).
  void record(const Vec7& q_rad) noexcept {
    q2_ = q1_;
    q1_ = q_rad;
    ++counters_.unchecked;
  }
  [[nodiscard]] bool primed() const noexcept { return primed_; }

  /// The violation bits of `q` as the next command (0: it passes). Does not change the history.
  [[nodiscard]] std::uint8_t violations_of(const Vec7& q) const noexcept {
    std::uint8_t bad = kStreamOk;
    const double T = period_s_;
    for (int k = 0; k < kJoints; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (!std::isfinite(q[i])) {
        bad |= kStreamNonFinite;
        continue;
      }
      const double over = std::max(q[i] - limits_.hi_rad[i], limits_.lo_rad[i] - q[i]);
      const double over_before = std::max(q1_[i] - limits_.hi_rad[i], limits_.lo_rad[i] - q1_[i]);
      if (over > kPosition_rad && over > over_before + kPosition_rad) bad |= kStreamPosition;
      const double v = (q[i] - q1_[i]) / T;
      if (std::abs(v) > limits_.v_max_rad_s[i] * (1.0 + kRelative) + kVelocity_rad_s) {
        bad |= kStreamVelocity;
      }
      const double a = (q[i] - 2.0 * q1_[i] + q2_[i]) / (T * T);
      if (std::abs(a) > limits_.a_max_rad_s2[i] * (1.0 + kRelative) + kAcceleration_rad_s2) {
        bad |= kStreamAcceleration;
      }
    }
    return bad;
  }

  /// The braking step from the history: each joint's velocity toward zero by at most a_max T.
  [[nodiscard]] Vec7 braking_step() const noexcept {
    Vec7 out;
    const double T = period_s_;
    for (int k = 0; k < kJoints; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double v = (q1_[i] - q2_[i]) / T;
      const double dv = std::min(std::abs(v), limits_.a_max_rad_s2[i] * T);
      out[i] = q1_[i] + (v - std::copysign(dv, v)) * T;
    }
    return out;
  }

  /// Checks `q` as the next command. Returns 0 with `sent` = `q` when it passes; otherwise the
  /// violation bits with `sent` = the braking step. Either way `sent` becomes the newest entry of
  /// the history. An unprimed check (no history) counts as a non-finite violation and starts the
  /// history at `q` if it is finite.
  [[nodiscard]] std::uint8_t check(const Vec7& q, Vec7& sent) noexcept {
    ++counters_.checked;
    if (!primed_) {
      ++counters_.violations;
      ++counters_.non_finite;
      if (q.map().allFinite()) reset(q);
      sent = q;
      return kStreamNonFinite;
    }
    const std::uint8_t bad = violations_of(q);
    if (bad == kStreamOk) {
      sent = q;
    } else {
      ++counters_.violations;
      if (bad & kStreamPosition) ++counters_.position;
      if (bad & kStreamVelocity) ++counters_.velocity;
      if (bad & kStreamAcceleration) ++counters_.acceleration;
      if (bad & kStreamNonFinite) ++counters_.non_finite;
      sent = braking_step();
    }
    q2_ = q1_;
    q1_ = sent;
    return bad;
  }

  /// Puts the braking step in the history and returns it in `sent`: what a driver sends when it
  /// must substitute a command of its own (a hold brakes, it never stops at once).
  void brake(Vec7& sent) noexcept {
    sent = braking_step();
    ++counters_.braked;
    q2_ = q1_;
    q1_ = sent;
  }

  /// True when the history is at rest (the robot's last two periods equal).
  [[nodiscard]] bool at_rest() const noexcept { return !differs(q1_, q2_); }
  [[nodiscard]] const Vec7& last() const noexcept { return q1_; }
  [[nodiscard]] const Vec7& before_last() const noexcept { return q2_; }
  [[nodiscard]] const StreamLimits& limits() const noexcept { return limits_; }
  [[nodiscard]] const StreamCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }

 private:
  static bool differs(const Vec7& a, const Vec7& b) noexcept {
    for (int k = 0; k < kJoints; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (!(std::abs(a[i] - b[i]) <= kRebaseTolerance_rad)) return true;
    }
    return false;
  }

  StreamLimits limits_{};
  double period_s_ = 0.0;
  Vec7 q1_ = Vec7::zero();  // q[k-1]
  Vec7 q2_ = Vec7::zero();  // q[k-2]
  bool primed_ = false;
  StreamCounters counters_;
};

}  // namespace juggler::hal
