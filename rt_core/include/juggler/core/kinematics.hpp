#pragma once
// Forward kinematics and the paddle Jacobian of the 7-joint chain, fixed-size Eigen, no allocation.
#include <Eigen/Geometry>

#include <array>

#include "juggler/core/robot_model.hpp"

namespace juggler::core {

using Jacobian = Eigen::Matrix<double, 6, kJoints>;

/// Paddle pose and Jacobian at one joint configuration, all in the robot base ("world") frame.
struct PaddleKinematics {
  Eigen::Isometry3d W_T_paddle = Eigen::Isometry3d::Identity();
  /// Rows 0-2: linear velocity of the paddle origin (m/s per rad/s); rows 3-5: angular velocity.
  Jacobian J = Jacobian::Zero();
};

class Kinematics {
 public:
  explicit Kinematics(const RobotModel& model) noexcept;

  /// Pose and Jacobian of the paddle at `q_rad`. Any thread; no allocation.
  void paddle(const Vec7& q_rad, PaddleKinematics& out) const noexcept;

  /// Pose of link i (0 = base, 7 = link 7) at `q_rad`, in the world frame.
  [[nodiscard]] Eigen::Isometry3d link_pose(const Vec7& q_rad, int link) const noexcept;

 private:
  std::array<Eigen::Isometry3d, kJoints> parent_T_joint_{};  // fixed origin of each joint
  std::array<Vec3, kJoints> axis_{};
  Eigen::Isometry3d L7_T_paddle_ = Eigen::Isometry3d::Identity();
};

}  // namespace juggler::core
