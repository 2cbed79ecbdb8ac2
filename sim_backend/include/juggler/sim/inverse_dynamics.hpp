#pragma once
// Inverse dynamics of the arm as the plant models it (seven pins in series, the paddle disk lumped
// into link 7, gravity along -z): the recursive Newton-Euler algorithm, fixed-size Eigen, no
// allocation. The plant's joint servo uses it for its computed torque.
//
// Plain C++17 on purpose: the Simbody translation unit (built as C++17) includes it.
#include <Eigen/Geometry>

#include <array>

#include "juggler/core/robot_model.hpp"

namespace juggler::sim {

/// Gravity of the simulated world (m/s^2), along the world's -z.
inline constexpr double kGravity_mps2 = 9.81;

/// Mass properties of one link as the plant models it, in that link's frame.
struct LinkInertia {
  double mass_kg = 0.0;
  core::Vec3 com_m = core::Vec3::Zero();            ///< centre of mass (m)
  core::Mat3 I_origin_kgm2 = core::Mat3::Zero();    ///< inertia about the link origin (kg m^2)
};

/// Each link's mass properties from `model`, with the paddle disk (solid, `model.paddle`'s
/// radius, thickness and mass, centred at `L7_T_paddle`) lumped into link 7. The one definition
/// the Simbody plant and `InverseDynamics` share. Any thread; no allocation.
[[nodiscard]] std::array<LinkInertia, core::kJoints> plant_link_inertias(
    const core::RobotModel& model) noexcept;

class InverseDynamics {
 public:
  /// Start-up: takes the chain (joint origins and axes, as `core::Kinematics`) and the
  /// inertias of `plant_link_inertias(model)`. No allocation.
  explicit InverseDynamics(const core::RobotModel& model) noexcept;

  /// Joint torques tau = M(q) qdd + c(q, qdot) + g(q) (N m) that give the arm the joint
  /// accelerations `qdd_rad_s2` at (`q_rad`, `qdot_rad_s`), with gravity and no other external
  /// force. Any thread; no allocation; about a microsecond.
  void torques(const core::Vec7& q_rad, const core::Vec7& qdot_rad_s, const core::Vec7& qdd_rad_s2,
               core::Vec7& tau_nm) const noexcept;

 private:
  std::array<core::Mat3, core::kJoints> R_parent_joint_{};  // fixed rotation of each joint origin
  std::array<core::Vec3, core::kJoints> p_parent_joint_{};  // joint origin in the parent link (m)
  std::array<core::Vec3, core::kJoints> axis_{};            // unit, in the joint's own link
  std::array<LinkInertia, core::kJoints> link_{};
};

}  // namespace juggler::sim
