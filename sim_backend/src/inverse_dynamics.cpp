#include "juggler/sim/inverse_dynamics.hpp"

namespace juggler::sim {
namespace {

constexpr std::size_t kN = static_cast<std::size_t>(core::kJoints);

/// Inertia (kg m^2) about the body origin, in body axes, of a body with mass m, centre of mass c
/// and principal inertia diag(I_c) about c along axes rotated by R from the body axes.
core::Mat3 inertia_about_origin(double m, const core::Vec3& c, const core::Mat3& R,
                                const core::Vec3& I_c) noexcept {
  const core::Mat3 rotated = R * I_c.asDiagonal() * R.transpose();
  const core::Mat3 shift = m * (c.squaredNorm() * core::Mat3::Identity() - c * c.transpose());
  const core::Mat3 I = rotated + shift;
  return 0.5 * (I + I.transpose());
}

}  // namespace

std::array<LinkInertia, core::kJoints> plant_link_inertias(const core::RobotModel& model) noexcept {
  std::array<LinkInertia, core::kJoints> out{};
  for (std::size_t j = 0; j < kN; ++j) {
    const core::Inertial& link = model.joints[j].link;
    LinkInertia& li = out[j];
    li.mass_kg = link.mass_kg;
    li.com_m = link.com_m;
    li.I_origin_kgm2 = inertia_about_origin(li.mass_kg, li.com_m, core::Mat3::Identity(),
                                            link.principal_inertia_kgm2);
  }
  // The paddle disk, welded to link 7, lumped into it.
  const core::Paddle& paddle = model.paddle;
  LinkInertia& l7 = out[kN - 1];
  const double r = paddle.radius_m;
  const double t = paddle.thickness_m;
  const double mp = paddle.mass_kg;
  const core::Vec3 I_disk(mp * (3 * r * r + t * t) / 12.0, mp * (3 * r * r + t * t) / 12.0,
                          mp * r * r / 2.0);
  const core::Vec3 p = paddle.L7_T_paddle.translation();
  l7.I_origin_kgm2 += inertia_about_origin(mp, p, paddle.L7_T_paddle.linear(), I_disk);
  l7.com_m = (l7.mass_kg * l7.com_m + mp * p) / (l7.mass_kg + mp);
  l7.mass_kg += mp;
  return out;
}

InverseDynamics::InverseDynamics(const core::RobotModel& model) noexcept
    : link_(plant_link_inertias(model)) {
  for (std::size_t j = 0; j < kN; ++j) {
    const core::Joint& joint = model.joints[j];
    R_parent_joint_[j] = core::rpy_to_matrix(joint.origin_rpy_rad);
    p_parent_joint_[j] = joint.origin_xyz_m;
    axis_[j] = joint.axis.normalized();
  }
}

void InverseDynamics::torques(const core::Vec7& q_rad, const core::Vec7& qdot_rad_s,
                              const core::Vec7& qdd_rad_s2, core::Vec7& tau_nm) const noexcept {
  using core::Mat3;
  using core::Vec3;
  // Everything of link j is in link j's own frame. R[j] turns link j's frame into its parent's.
  std::array<Mat3, kN> R;
  std::array<Vec3, kN> F;  // net force on link j (N)
  std::array<Vec3, kN> N;  // net moment on link j about its origin (N m)

  // Outward: velocities and accelerations. Gravity enters as an upward acceleration of the base.
  Vec3 w = Vec3::Zero();
  Vec3 dw = Vec3::Zero();
  Vec3 a = Vec3(0.0, 0.0, kGravity_mps2);
  for (std::size_t j = 0; j < kN; ++j) {
    const int i = static_cast<int>(j);
    const Vec3& z = axis_[j];
    const Vec3& p = p_parent_joint_[j];
    R[j] = R_parent_joint_[j] * Eigen::AngleAxisd(q_rad[i], z).toRotationMatrix();
    const Mat3 Rt = R[j].transpose();
    const Vec3 a_origin = Rt * (a + dw.cross(p) + w.cross(w.cross(p)));
    const Vec3 w_parent = Rt * w;
    const Vec3 w_joint = qdot_rad_s[i] * z;
    w = w_parent + w_joint;
    dw = Rt * dw + w_parent.cross(w_joint) + qdd_rad_s2[i] * z;
    a = a_origin;

    const LinkInertia& L = link_[j];
    F[j] = L.mass_kg * (a + dw.cross(L.com_m) + w.cross(w.cross(L.com_m)));
    N[j] = L.I_origin_kgm2 * dw + w.cross(L.I_origin_kgm2 * w) + L.mass_kg * L.com_m.cross(a);
  }

  // Inward: what each joint transmits to its link, projected on the joint axis.
  Vec3 f = Vec3::Zero();  // from link j onto link j+1, in link j+1's frame
  Vec3 n = Vec3::Zero();
  for (std::size_t k = kN; k-- > 0;) {
    Vec3 f_j = F[k];
    Vec3 n_j = N[k];
    if (k + 1 < kN) {
      const Vec3 f_child = R[k + 1] * f;
      f_j += f_child;
      n_j += R[k + 1] * n + p_parent_joint_[k + 1].cross(f_child);
    }
    f = f_j;
    n = n_j;
    tau_nm[static_cast<int>(k)] = axis_[k].dot(n);
  }
}

}  // namespace juggler::sim
