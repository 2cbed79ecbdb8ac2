#include "juggler/core/kinematics.hpp"

namespace juggler::core {

Kinematics::Kinematics(const RobotModel& model) noexcept : L7_T_paddle_(model.paddle.L7_T_paddle) {
  for (int i = 0; i < kJoints; ++i) {
    const Joint& j = model.joints[static_cast<std::size_t>(i)];
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rpy_to_matrix(j.origin_rpy_rad);
    T.translation() = j.origin_xyz_m;
    parent_T_joint_[static_cast<std::size_t>(i)] = T;
    axis_[static_cast<std::size_t>(i)] = j.axis.normalized();
  }
}

Eigen::Isometry3d Kinematics::link_pose(const Vec7& q_rad, int link) const noexcept {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < link && i < kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * parent_T_joint_[k] * Eigen::AngleAxisd(q_rad[i], axis_[k]);
  }
  return T;
}

void Kinematics::paddle(const Vec7& q_rad, PaddleKinematics& out) const noexcept {
  std::array<Vec3, kJoints> origin{};
  std::array<Vec3, kJoints> axis_w{};
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int i = 0; i < kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    T = T * parent_T_joint_[k];
    origin[k] = T.translation();
    axis_w[k] = T.linear() * axis_[k];
    T = T * Eigen::AngleAxisd(q_rad[i], axis_[k]);
  }
  out.W_T_paddle = T * L7_T_paddle_;
  const Vec3 p = out.W_T_paddle.translation();
  for (int i = 0; i < kJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.J.block<3, 1>(0, i) = axis_w[k].cross(p - origin[k]);
    out.J.block<3, 1>(3, i) = axis_w[k];
  }
}

}  // namespace juggler::core
