#include "juggler/core/reach.hpp"

#include <algorithm>
#include <cmath>

#include "juggler/core/kinematics.hpp"

namespace juggler::core {

namespace {
constexpr int kShoulder = 2, kElbow = 4, kWrist = 6;  // A2, A4, A6: link_pose(q, i) is at Ai
}  // namespace

double PaddleReach::centre_at(double z_m) const noexcept {
  const double dz = z_m - wrist_up_m - shoulder_z_m;
  if (std::abs(dz) >= arm_m) return 0.0;
  return shoulder_r_m + std::sqrt(arm_m * arm_m - dz * dz) + wrist_out_m;
}

PaddleReach paddle_reach(const RobotModel& model) noexcept {
  const Kinematics kin(model);
  const Vec7& home = model.q_home_rad;
  PaddleReach r;
  const Vec3 shoulder = kin.link_pose(home, kShoulder).translation();
  r.shoulder_z_m = shoulder.z();
  r.shoulder_r_m = shoulder.head<2>().norm();
  // The elbow (A4) that stretches the arm furthest, searched over its range (straight, 0, on
  // the iiwa): the wrist's distance from the shoulder depends on A4 alone when A3 rolls about
  // the upper arm.
  const Joint& elbow = model.joints[kElbow - 1];
  r.arm_m = 0.0;
  Vec7 q = home;
  for (int k = 0; k <= 2000; ++k) {
    q[kElbow - 1] = elbow.q_min_rad + (elbow.q_max_rad - elbow.q_min_rad) * k / 2000.0;
    const Vec3 w = kin.link_pose(q, kWrist).translation();
    r.arm_m = std::max(r.arm_m, (w - kin.link_pose(q, kShoulder).translation()).norm());
  }
  // The paddle centre relative to the wrist, in the paddle's frame (z its face normal): with the
  // face up, its xy part is horizontal and its z part vertical, whatever the paddle's yaw.
  PaddleKinematics pk;
  kin.paddle(home, pk);
  const Vec3 d = pk.W_T_paddle.linear().transpose() *
                 (pk.W_T_paddle.translation() - kin.link_pose(home, kWrist).translation());
  r.wrist_out_m = d.head<2>().norm();
  r.wrist_up_m = d.z();
  r.radius_m = model.paddle.radius_m;
  r.home_z_m = pk.W_T_paddle.translation().z();
  return r;
}

}  // namespace juggler::core
