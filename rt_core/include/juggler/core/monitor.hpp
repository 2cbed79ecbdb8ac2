#pragma once
// The command-stream monitor: the last stage before `Arm::send`, an independent re-check of the
// joint-position commands the arm actually receives.
//
// It keeps its own history of the commands sent and checks, per joint, with its own arithmetic
// (finite differences of positions, not the limiter's velocities):
//   position      q[k] inside [q_min + margin, q_max - margin], or, while outside, no further
//                 out than q[k-1] (a start beyond the band may only return);
//   velocity      |q[k] - q[k-1]| / T <= qd_max;
//   acceleration  |q[k] - 2 q[k-1] + q[k-2]| / T^2 <= qdd_max;
//   finite        every value finite.
// The limits are rebuilt here from the model and the params, not taken from the limiter. A
// command that fails is replaced by the monitor's own braking step (each joint's velocity taken
// toward zero by at most qdd_max T), which is what is sent; the violation is counted.
#include <array>
#include <cstdint>

#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"

namespace juggler::core {

enum MonitorViolation : std::uint8_t {
  kMonitorOk = 0,
  kMonitorPosition = 1 << 0,
  kMonitorVelocity = 1 << 1,
  kMonitorAcceleration = 1 << 2,
  kMonitorNonFinite = 1 << 3,
};

struct MonitorCounters {
  std::uint64_t checked = 0;        ///< commands checked
  std::uint64_t violations = 0;     ///< commands that failed any check (and were replaced)
  std::uint64_t position = 0;       ///< ... by kind (one command may count in several)
  std::uint64_t velocity = 0;
  std::uint64_t acceleration = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t resets = 0;         ///< history restarts (activation, CONNECTING)
  std::uint64_t unchecked = 0;      ///< commands recorded unchecked (session not commanding)
};

class CommandMonitor {
 public:
  /// Start-up only. `period_s` is the arm's send period T.
  CommandMonitor(const RobotModel& model, const IkParams& params, double period_s) noexcept;

  /// Restarts the history: the robot is taken to be at rest at `q_robot_rad` (its own commanded
  /// position), so the next command is checked against it.
  void reset(const Vec7& q_robot_rad) noexcept;
  /// Appends `q_rad` to the history without checking it: a command sent while the robot's session
  /// does not take commands (the robot holds its own position meanwhile). The stream's continuity
  /// is then judged from the first command that takes effect again.
  void record(const Vec7& q_rad) noexcept {
    q2_ = q1_;
    q1_ = q_rad;
    ++counters_.unchecked;
  }
  /// True once `reset` has given it a history.
  [[nodiscard]] bool primed() const noexcept { return primed_; }

  /// Checks `q_rad` as the next command. Returns 0 and leaves `sent` = `q_rad` when it passes;
  /// otherwise the violation bits, with `sent` = the monitor's braking step. Either way `sent`
  /// becomes the history's newest entry. Call `reset` first (an unprimed check counts as a
  /// violation). Loop thread; allocation-free.
  [[nodiscard]] std::uint8_t check(const Vec7& q_rad, Vec7& sent) noexcept;

  [[nodiscard]] const MonitorCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }

 private:
  [[nodiscard]] std::uint8_t violations_of(const Vec7& q) const noexcept;

  std::array<double, kJoints> lo_{}, hi_{}, qd_max_{}, qdd_max_{};
  double period_s_;
  Vec7 q1_ = Vec7::Zero();  // q[k-1]
  Vec7 q2_ = Vec7::Zero();  // q[k-2]
  bool primed_ = false;
  MonitorCounters counters_;
};

}  // namespace juggler::core
