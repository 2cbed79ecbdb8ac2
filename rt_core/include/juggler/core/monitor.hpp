#pragma once
// The command-stream monitor: the last stage before `Arm::send`, an independent re-check of the
// joint-position commands the arm actually receives.
//
// The arithmetic is the HAL's stream check (hal/stream_monitor.hpp), the one every driver that
// substitutes a command uses too: per joint, with finite differences of positions (not the
// limiter's velocities), position inside [q_min + margin, q_max - margin] (or, while outside, no
// further out than q[k-1]), |q[k] - q[k-1]| / T <= qd_max, |q[k] - 2 q[k-1] + q[k-2]| / T^2 <=
// qdd_max, every value finite. The limits are rebuilt here from the model and the params, not
// taken from the limiter. A command that fails is replaced by the braking step (each joint's
// velocity taken toward zero by at most qdd_max T), which is what is sent; the violation is
// counted.
//
// The history is what the robot did: while the session takes commands, the executive re-bases it
// every cycle on the robot's reported commanded positions of its last two periods, so a period the
// robot held (a lost message, a late answer, a stall) is judged as the zero velocity it was.
#include <cstdint>

#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/hal/stream_monitor.hpp"

namespace juggler::core {

enum MonitorViolation : std::uint8_t {
  kMonitorOk = hal::kStreamOk,
  kMonitorPosition = hal::kStreamPosition,
  kMonitorVelocity = hal::kStreamVelocity,
  kMonitorAcceleration = hal::kStreamAcceleration,
  kMonitorNonFinite = hal::kStreamNonFinite,
};

using MonitorCounters = hal::StreamCounters;

/// The stream limits of `model` with `params`' margin and scales (the band, qd_max, qdd_max).
[[nodiscard]] hal::StreamLimits stream_limits(const RobotModel& model,
                                              const IkParams& params) noexcept;

class CommandMonitor {
 public:
  /// Start-up only. `period_s` is the arm's send period T.
  CommandMonitor(const RobotModel& model, const IkParams& params, double period_s) noexcept
      : stream_(stream_limits(model, params), period_s) {}

  /// Restarts the history: the robot is taken to be at rest at `q_robot_rad` (its own commanded
  /// position), so the next command is checked against it.
  void reset(const Vec7& q_robot_rad) noexcept { stream_.reset(hal::Vec7::from(q_robot_rad)); }
  /// Replaces the history by the robot's commanded positions of its last two periods (`q1` the
  /// last, `q0` the one before; equal when it held). Counted in `rebased` when it differs.
  void rebase(const Vec7& q1, const Vec7& q0) noexcept {
    stream_.rebase(hal::Vec7::from(q1), hal::Vec7::from(q0));
  }
  /// Appends `q_rad` to the history without checking it: a command sent while the robot's session
  /// does not take commands (the robot holds its own position meanwhile).
  void record(const Vec7& q_rad) noexcept { stream_.record(hal::Vec7::from(q_rad)); }
  /// True once `reset` or `rebase` has given it a history.
  [[nodiscard]] bool primed() const noexcept { return stream_.primed(); }

  /// Checks `q_rad` as the next command. Returns 0 and leaves `sent` = `q_rad` when it passes;
  /// otherwise the violation bits, with `sent` = the monitor's braking step. Either way `sent`
  /// becomes the history's newest entry. Call `reset` first (an unprimed check counts as a
  /// violation). Loop thread; allocation-free.
  [[nodiscard]] std::uint8_t check(const Vec7& q_rad, Vec7& sent) noexcept {
    hal::Vec7 out;
    const std::uint8_t bad = stream_.check(hal::Vec7::from(q_rad), out);
    sent = out.map();
    return bad;
  }

  [[nodiscard]] const MonitorCounters& counters() const noexcept { return stream_.counters(); }
  [[nodiscard]] double period_s() const noexcept { return stream_.period_s(); }

 private:
  hal::StreamMonitor stream_;
};

}  // namespace juggler::core
