#pragma once
// The ball-paddle contact model: sphere against a solid disk, and the spring-damper whose
// damping gives a chosen coefficient of restitution. Pure functions; no Simbody.
#include <Eigen/Core>

namespace juggler::sim {

/// Geometry of a sphere against a solid disk (a short cylinder), in the disk frame P:
/// origin at the disk centre (mid-plane), z the face normal, faces at z = +-half_thickness.
struct DiskContact {
  double penetration_m = 0.0;  ///< > 0 when overlapping; else minus the gap
  Eigen::Vector3d normal_P = Eigen::Vector3d::UnitZ();  ///< unit, from the disk toward the ball
  Eigen::Vector3d point_P = Eigen::Vector3d::Zero();    ///< closest point of the disk (P)
};

/// Closest point of the solid disk to the sphere centre `centre_P`, the outward normal there and
/// the penetration. A centre inside the disk is pushed out through the nearest face or the rim,
/// so a ball that sinks in is still pushed back the way it came. Any thread; no allocation.
[[nodiscard]] DiskContact sphere_disk_contact(const Eigen::Vector3d& centre_P,
                                              double sphere_radius_m, double disk_radius_m,
                                              double half_thickness_m) noexcept;

/// Restitution of the one-sided linear spring-damper f = max(0, k d + c d'), c = 2 zeta
/// sqrt(k m): the ball leaves when the force first returns to zero (before the spring is
/// relaxed), escaping the damper's late pull, so this is above the two-sided
/// exp(-zeta pi / sqrt(1 - zeta^2)). Independent of the impact speed and of k. `zeta` in [0, 1).
[[nodiscard]] double one_sided_restitution(double zeta) noexcept;

/// The damping ratio that makes `one_sided_restitution` equal `restitution` (clamped to
/// [0.01, 1]). Start-up only (a bisection, no allocation).
[[nodiscard]] double damping_ratio_for_restitution(double restitution) noexcept;

}  // namespace juggler::sim
