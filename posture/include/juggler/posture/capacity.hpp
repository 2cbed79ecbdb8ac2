#pragma once
// What a posture lets the stroke do: the largest vertical paddle acceleration with the rest of the
// paddle's task held (x, y and both tilts), inside each joint's acceleration limit and, if asked,
// its torque limit against gravity; the largest vertical paddle speed inside the joint speed
// limits; the paddle's effective vertical mass. At zero speed each is a small linear program
// (docs/posture.md). Start-up and tools only: allocates.
#include <Eigen/Core>

#include <string>

#include "juggler/core/kinematics.hpp"
#include "juggler/core/robot_model.hpp"

namespace juggler::posture {

using core::Vec7;
using Mat7 = Eigen::Matrix<double, core::kJoints, core::kJoints>;

/// The arm's rigid-body dynamics at rest: the joint-space mass matrix with the armature on its
/// diagonal (kg m^2; the paddle lumped into link 7, as the plant builds it) and the joint torques
/// that hold the arm still against gravity (N m).
struct Dynamics {
  Mat7 M = Mat7::Zero();
  Vec7 holding_torque_Nm = Vec7::Zero();
};
[[nodiscard]] Dynamics rigid_body_dynamics(const core::RobotModel& model,
                                           const core::Kinematics& kin, const Vec7& q_rad);

/// max c.x subject to A x <= b, with b >= 0 (x = 0 feasible), x free. The simplex method with
/// Bland's rule. `ok` is false when the program is unbounded.
struct LpResult {
  bool ok = false;
  double value = 0.0;
  Eigen::VectorXd x;
};
[[nodiscard]] LpResult maximise(const Eigen::VectorXd& c, const Eigen::MatrixXd& A,
                                const Eigen::VectorXd& b);

struct CapacityOptions {
  bool torque_rows = true;  ///< tau_min <= (M + A) qdd + g(q) <= tau_max; false: the box alone
  double gravity_mps2 = 9.81;
  /// The task direction whose rate the program maximises, in [v_x v_y v_z w_x w_y], the rest of
  /// the task held: the vertical stroke (the default), or e.g. a horizontal pull (`inward_mps2`).
  Eigen::Matrix<double, 5, 1> task_direction =
      (Eigen::Matrix<double, 5, 1>() << 0, 0, 1, 0, 0).finished();
  /// The tilt lever (docs/posture.md): 0 holds both tilts (the IK's task); > 0 frees the two tilt
  /// rows, the paddle's angular acceleration about world x and y bounded by this (rad/s^2; +inf:
  /// free). x and y stay held. The speed and pseudo-inverse figures keep the tilts held.
  double tilt_accel_max_rad_s2 = 0.0;
};

/// One posture's capacity. `feasible` is false when gravity alone exceeds a torque limit.
struct Capacity {
  bool feasible = false;
  double up_mps2 = 0.0;    ///< largest upward vertical paddle acceleration, rest of the task held
  double down_mps2 = 0.0;  ///< largest downward one
  double a_mps2 = 0.0;     ///< the smaller: what a stroke that reverses can count on
  std::string binding;     ///< the limits tight at the smaller side, e.g. "A2 qdd, A4 tau"
  /// The joint motion of that side's optimum per unit vertical paddle rate, the rest of the task
  /// held ((rad/s) per (m/s), or (rad/s^2) per (m/s^2)): what the IK's stroke synergy follows.
  Vec7 direction = Vec7::Zero();
  /// The paddle's angular rate about world (x, y) along `direction` per unit vertical rate
  /// ((rad/s) per (m/s)): zero with the tilts held.
  Eigen::Vector2d tilt_direction = Eigen::Vector2d::Zero();
  /// What a differential IK that solves the task by a pseudo-inverse realises at zero speed: the
  /// vertical acceleration at which its joint motion meets the first acceleration limit, for the
  /// plain (minimum-norm) pseudo-inverse and for one weighted by the acceleration limits squared.
  double minimum_norm_mps2 = 0.0;
  double limit_weighted_mps2 = 0.0;
  double velocity_mps = 0.0;       ///< largest vertical paddle speed, rest held, joint speed box
  double effective_mass_kg = 0.0;  ///< 1 / (e_z' J_v M^-1 J_v' e_z) at the paddle centre
};
[[nodiscard]] Capacity vertical_capacity(const core::RobotModel& model, const core::Kinematics& kin,
                                         const Vec7& q_rad, const CapacityOptions& options = {});

/// The restitution below which no stroke within `a_mps2` holds the apex: (2g - a) / (2g + a).
[[nodiscard]] double restitution_floor(double a_mps2, double gravity_mps2 = 9.81) noexcept;

}  // namespace juggler::posture
