#pragma once
// The robot as the control core sees it: kinematic chain, limits, inertias, paddle mount.
// Filled once at start-up from a model file in cfg/robots/ (see juggler::cfg::load_robot_model).
#include <Eigen/Geometry>

#include <array>
#include <string>

#include "juggler/hal/vec.hpp"

namespace juggler::core {

inline constexpr int kJoints = hal::kJoints;
using Vec3 = Eigen::Vector3d;
using Vec7 = Eigen::Matrix<double, kJoints, 1>;
using Mat3 = Eigen::Matrix3d;

/// Mass properties of one rigid body, in that body's frame.
struct Inertial {
  double mass_kg = 0.0;
  Vec3 com_m = Vec3::Zero();                   ///< centre of mass in the body frame (m)
  Vec3 principal_inertia_kgm2 = Vec3::Zero();  ///< Ixx, Iyy, Izz about the COM, body axes
};

/// One revolute joint and the link it moves.
struct Joint {
  Vec3 origin_xyz_m = Vec3::Zero();    ///< child frame origin in the parent frame at q = 0 (m)
  Vec3 origin_rpy_rad = Vec3::Zero();  ///< child frame orientation in the parent (URDF r-p-y)
  Vec3 axis = Vec3::UnitZ();           ///< rotation axis in the child frame (unit)
  double q_min_rad = 0.0;
  double q_max_rad = 0.0;
  double qd_max_rad_s = 0.0;    ///< velocity limit
  double qdd_max_rad_s2 = 0.0;  ///< acceleration limit (chosen; see docs/tuning.md)
  double tau_max_Nm = 0.0;      ///< torque limit
  /// Reflected rotor inertia about the joint axis (kg m^2): gear ratio squared times the motor
  /// rotor's inertia; the plant adds it to the joint's own mass-matrix term (docs/armature.md).
  double armature_kgm2 = 0.0;
  Inertial link;  ///< the child link
};

/// The flat round paddle welded to link 7.
struct Paddle {
  double radius_m = 0.175;
  double thickness_m = 0.01;
  double mass_kg = 0.1;
  /// Pose of the paddle frame in the link-7 frame. Paddle frame: origin at the centre of the
  /// striking face's mid-plane, z along the face normal.
  Eigen::Isometry3d L7_T_paddle = Eigen::Isometry3d::Identity();
};

struct RobotModel {
  std::string name;
  Inertial base;
  std::array<Joint, kJoints> joints{};
  double flange_offset_m = 0.045;  ///< flange beyond the link-7 origin along link-7 z (m)
  Paddle paddle;
  Vec7 q_home_rad = Vec7::Zero();  ///< the juggling home pose
  /// The posture the IK's nullspace leans to while the law intercepts a ball falling toward the
  /// base (`intercept_q_rad`, from `juggler posture --intercept`); none: home is the only target
  bool has_intercept_posture = false;
  Vec7 q_intercept_rad = Vec7::Zero();
};

/// Rotation of URDF roll-pitch-yaw: R = Rz(yaw) * Ry(pitch) * Rx(roll).
[[nodiscard]] inline Mat3 rpy_to_matrix(const Vec3& rpy) noexcept {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

}  // namespace juggler::core
