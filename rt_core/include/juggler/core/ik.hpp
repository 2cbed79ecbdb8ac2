#pragma once
// Differential inverse kinematics on the paddle's 5-D task and the joint limits that every
// command passes through before it leaves the core.
#include "juggler/core/kinematics.hpp"
#include "juggler/core/law.hpp"
#include "juggler/core/params.hpp"

namespace juggler::core {

/// Damped least squares on [v_x v_y v_z w_x w_y] (yaw is free: the paddle is round) with a
/// nullspace pull toward the home pose; or (`IkMode::kPseudoInverse`) the paper code's plain
/// pseudo-inverse, non-finite at an exact singularity.
class DifferentialIk {
 public:
  DifferentialIk(const RobotModel& model, const IkParams& params) noexcept;

  /// Joint velocities (rad/s) realising `task` at configuration `q_rad` with Jacobian `J`.
  /// No allocation. Always finite for finite inputs.
  [[nodiscard]] Vec7 solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad) const noexcept;
  /// The same with the nullspace leaning to `q_target` at `K_null` (1/s) instead of the model's
  /// home at `IkParams::K_null` (the intercept posture, docs/tuning.md).
  [[nodiscard]] Vec7 solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad,
                           const Vec7& q_target, double K_null) const noexcept;

  /// The saturation step (`IkParams::saturation`, damped mode; otherwise `qd` unchanged): while a
  /// joint of `qd` lies outside [`lo`, `hi`], the one furthest out is held at the edge it crossed
  /// and the task motion its excess carried, J5 (qd - held), is given to the joints not held, by
  /// the damped minimum-norm correction; at most one pass per joint. What the joints not held
  /// cannot carry (too few left, a singular remainder) stays for the limiter to scale. Fixed
  /// size, no allocation; finite for finite inputs.
  [[nodiscard]] Vec7 saturate(const Vec7& qd, const Jacobian& J, const Vec7& lo,
                              const Vec7& hi) const noexcept;

  /// sqrt(det(J5 J5^T)) of the 5-D task Jacobian; 0 at a singularity.
  [[nodiscard]] static double manipulability(const Jacobian& J) noexcept;

 private:
  /// lambda^2 for the damped solve with J5 J5^T = `JJt` (Nakamura & Hanafusa's rule).
  template <typename Mat>
  [[nodiscard]] double damping_squared(const Mat& JJt) const noexcept;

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
  /// No velocity satisfied the acceleration limit and the braking bound together (the state was
  /// already beyond its braking box): the joint brakes at the acceleration limit and the position
  /// margin gives. The executive raises `Fault::kLimitOverrun`.
  kLimitOverrun = 1 << 4,
};

struct LimitedCommand {
  Vec7 q_rad;     ///< next joint position command q[k]
  Vec7 qd_rad_s;  ///< (q[k] - q[k-1]) / T
  std::uint8_t flags = kLimitNone;
};

/// Joint limits for a sequence of position commands sent every T seconds.
///
/// With q[k-1] = `q_prev` and v[k-1] = (q[k-1] - q[k-2]) / T = `qd_prev`, the command it returns
/// satisfies, for every joint, whenever the previous command did (the invariant):
///   |v[k]| <= qd_max,   |v[k] - v[k-1]| / T <= qdd_max,
///   q[k] inside [q_min + margin, q_max - margin], and from q[k] the discrete braking sequence
///   (velocity reduced by qdd_max T each step) stops inside that band too.
/// Velocity and acceleration scale the whole vector (the paddle keeps its direction of motion);
/// the position bounds act per joint. A state outside the invariant (moving toward a bound it can
/// no longer brake for) keeps the acceleration limit and sets `kLimitOverrun`; a command outside
/// the band never moves further out.
class JointLimiter {
 public:
  JointLimiter(const RobotModel& model, const IkParams& params) noexcept;

  /// From the last command (`q_prev`, `qd_prev`) toward joint velocity `qd_des` over `dt_s`.
  /// A non-finite `qd_des` is treated as a request to brake (and flagged `kLimitNonFinite`).
  [[nodiscard]] LimitedCommand apply(const Vec7& q_prev, const Vec7& qd_prev, const Vec7& qd_des,
                                     double dt_s) const noexcept;

  /// The velocity box the command from `q_prev` must lie in over `dt_s`: per joint, the velocity
  /// limit and the discrete braking bound toward each side of the band (0 on a side the joint is
  /// already beyond: never further out). It always holds 0. `apply` scales into it.
  void velocity_box(const Vec7& q_prev, double dt_s, Vec7& lo, Vec7& hi) const noexcept;

  /// Largest speed toward a bound `room` away (>= 0) from which the discrete braking sequence at
  /// deceleration `qdd_max` and period `dt_s`, this step included, travels at most `room`.
  [[nodiscard]] static double braking_speed(double room, double qdd_max, double dt_s) noexcept;

  /// True if `q_rad` lies inside the hard position limits (no margin).
  [[nodiscard]] bool inside_position_limits(const Vec7& q_rad) const noexcept;

  [[nodiscard]] const Vec7& velocity_limits() const noexcept { return qd_max_; }
  [[nodiscard]] const Vec7& acceleration_limits() const noexcept { return qdd_max_; }
  [[nodiscard]] const Vec7& lower_band() const noexcept { return q_lo_; }
  [[nodiscard]] const Vec7& upper_band() const noexcept { return q_hi_; }

 private:
  Vec7 q_min_, q_max_;     // hard limits
  Vec7 q_lo_, q_hi_;       // with the margin
  Vec7 qd_max_, qdd_max_;  // scaled by the params' fractions
};

}  // namespace juggler::core
