#include "juggler/sim/contact.hpp"

#include <algorithm>
#include <cmath>

namespace juggler::sim {

DiskContact sphere_disk_contact(const Eigen::Vector3d& c, double sphere_radius_m,
                                double disk_radius_m, double half_thickness_m) noexcept {
  DiskContact out;
  const double rho = std::hypot(c.x(), c.y());
  const double side = c.z() >= 0.0 ? 1.0 : -1.0;
  if (rho <= disk_radius_m) {
    const double depth_face = half_thickness_m - std::abs(c.z());  // < 0 outside the faces
    const double depth_rim = disk_radius_m - rho;
    if (depth_face <= 0.0 || depth_face <= depth_rim) {
      out.normal_P = Eigen::Vector3d(0.0, 0.0, side);
      out.point_P = Eigen::Vector3d(c.x(), c.y(), side * half_thickness_m);
      out.penetration_m = sphere_radius_m + depth_face;
    } else {
      // Centre inside the disk, nearer the rim than a face (rho > 0 here).
      const Eigen::Vector3d radial(c.x() / rho, c.y() / rho, 0.0);
      out.normal_P = radial;
      out.point_P = Eigen::Vector3d(radial.x() * disk_radius_m, radial.y() * disk_radius_m, c.z());
      out.penetration_m = sphere_radius_m + depth_rim;
    }
    return out;
  }
  // Beside the rim: the closest point is on the cylinder side or on a rim edge.
  const double zc = std::clamp(c.z(), -half_thickness_m, half_thickness_m);
  out.point_P = Eigen::Vector3d(c.x() / rho * disk_radius_m, c.y() / rho * disk_radius_m, zc);
  const Eigen::Vector3d d = c - out.point_P;
  const double dist = d.norm();  // > 0 because rho > disk radius
  out.normal_P = d / dist;
  out.penetration_m = sphere_radius_m - dist;
  return out;
}

double one_sided_restitution(double zeta) noexcept {
  // Unit impact speed, unit natural frequency: x(t) = e^{-zeta t} sin(wd t) / wd. The force
  // x + 2 zeta x' first returns to zero where tan(wd t) = -2 zeta wd / (1 - 2 zeta^2).
  constexpr double kPi = 3.14159265358979323846;
  const double z = std::clamp(zeta, 0.0, 0.999999);
  const double wd = std::sqrt(1.0 - z * z);
  const double phase = kPi - std::atan2(2.0 * z * wd, 1.0 - 2.0 * z * z);  // wd * t_release
  const double t = phase / wd;
  const double xdot = std::exp(-z * t) * (std::cos(phase) - z / wd * std::sin(phase));
  return -xdot;
}

double damping_ratio_for_restitution(double restitution) noexcept {
  const double e = std::clamp(restitution, 0.01, 1.0);
  if (e >= 1.0) return 0.0;
  double lo = 0.0;     // restitution 1
  double hi = 0.9999;  // restitution near 0
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (one_sided_restitution(mid) > e) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace juggler::sim
