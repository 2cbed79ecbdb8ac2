#pragma once
// How far from the robot's base axis the arm can hold the paddle face up: computed once at
// start-up from the robot model (shoulder, upper arm and forearm, the paddle's offset beyond the
// wrist), so it follows the model file, its home pose and the paddle's home height.
#include "juggler/core/robot_model.hpp"

namespace juggler::core {

/// The paddle's horizontal reach from the base axis (the base frame's z axis) with its face up.
/// The wrist (A6's origin) lies within `arm_m` of the shoulder (A2's origin); with the face up the
/// paddle centre sits `wrist_out_m` horizontally beyond the wrist and `wrist_up_m` above it. So at
/// height z the centre reaches r_s + sqrt(arm^2 - (z - wrist_up - z_s)^2) + wrist_out, and the
/// paddle's rim `radius_m` further. Joint limits and tilt are not in it (a face-up paddle with the
/// arm stretched is inside the limits on both shipped arms). The default reaches everywhere.
struct PaddleReach {
  double shoulder_z_m = 0.0;  ///< A2's origin above the base (m)
  double shoulder_r_m = 0.0;  ///< A2's origin from the base axis (m; 0 on the iiwa)
  double arm_m = 1e9;         ///< the wrist's largest distance from the shoulder: arm stretched
  double wrist_out_m = 0.0;   ///< paddle centre beyond the wrist, horizontally, face up (m)
  double wrist_up_m = 0.0;    ///< paddle centre above the wrist, face up (m)
  double radius_m = 0.0;      ///< the paddle's radius (m)
  double home_z_m = 0.0;      ///< the paddle centre's height at the home pose (m)

  /// The paddle centre's largest horizontal distance from the base axis at height `z_m` (0 where
  /// the wrist cannot get to that height at all).
  [[nodiscard]] double centre_at(double z_m) const noexcept;
  /// ... and its rim's: a ball landing further out cannot touch the paddle.
  [[nodiscard]] double rim_at(double z_m) const noexcept { return centre_at(z_m) + radius_m; }
  /// Both at the paddle's home height.
  [[nodiscard]] double centre_m() const noexcept { return centre_at(home_z_m); }
  [[nodiscard]] double rim_m() const noexcept { return rim_at(home_z_m); }
};

/// The reach of `model`'s paddle. Start-up only (a few thousand forward kinematics); no allocation.
[[nodiscard]] PaddleReach paddle_reach(const RobotModel& model) noexcept;

}  // namespace juggler::core
