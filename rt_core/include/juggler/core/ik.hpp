#pragma once
// Differential inverse kinematics on the paddle's 5-D task and the joint limits that every
// command passes through before it leaves the core.
#include "juggler/core/kinematics.hpp"
#include "juggler/core/law.hpp"
#include "juggler/core/params.hpp"

namespace juggler::core {

/// Damped least squares on [v_x v_y v_z w_x w_y] (yaw is free: the paddle is round) with a
/// nullspace pull toward the home pose.
class DifferentialIk {
 public:
  DifferentialIk(const RobotModel& model, const IkParams& params) noexcept;

  /// Joint velocities (rad/s) realising `task` at configuration `q_rad` with Jacobian `J`.
  /// No allocation. Always finite for finite inputs.
  [[nodiscard]] Vec7 solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad) const noexcept;

  /// sqrt(det(J5 J5^T)) of the 5-D task Jacobian; 0 at a singularity.
  [[nodiscard]] static double manipulability(const Jacobian& J) noexcept;

 private:
  IkParams params_;
  Vec7 q_home_;
};

/// Why the limiter changed a command (bits, for telemetry).
enum LimitFlags : std::uint8_t {
  kLimitNone = 0,
  kLimitVelocity = 1 << 0,
  kLimitAcceleration = 1 << 1,
  kLimitPosition = 1 << 2,
  kLimitNonFinite = 1 << 3,
};

struct LimitedCommand {
  Vec7 q_rad;      ///< next joint position command
  Vec7 qd_rad_s;   ///< the joint velocity it implies
  std::uint8_t flags = kLimitNone;
};

/// Joint position, velocity and acceleration limits. Velocity and acceleration scale the whole
/// joint vector (the paddle keeps its direction of motion); position limits, with a margin and a
/// braking distance, bound each joint. The result is always finite and inside every limit.
class JointLimiter {
 public:
  JointLimiter(const RobotModel& model, const IkParams& params) noexcept;

  /// From the last command (`q_prev`, `qd_prev`) toward joint velocity `qd_des` over `dt_s`.
  [[nodiscard]] LimitedCommand apply(const Vec7& q_prev, const Vec7& qd_prev, const Vec7& qd_des,
                                     double dt_s) const noexcept;

  /// True if `q_rad` lies inside the hard position limits (no margin).
  [[nodiscard]] bool inside_position_limits(const Vec7& q_rad) const noexcept;

  [[nodiscard]] const Vec7& velocity_limits() const noexcept { return qd_max_; }
  [[nodiscard]] const Vec7& acceleration_limits() const noexcept { return qdd_max_; }

 private:
  Vec7 q_min_, q_max_;        // hard limits
  Vec7 q_lo_, q_hi_;          // with the margin
  Vec7 qd_max_, qdd_max_;     // scaled by the params' fractions
};

}  // namespace juggler::core
