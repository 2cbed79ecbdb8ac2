#include "juggler/sim/contact.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace juggler::sim {
namespace {

constexpr double kR = 0.02;   // ball
constexpr double kD = 0.175;  // disk radius
constexpr double kH = 0.005;  // half thickness

TEST(SphereDiskContact, AboveTheFaceUsesTheFaceNormal) {
  const DiskContact c = sphere_disk_contact({0.05, -0.03, kH + kR - 0.001}, kR, kD, kH);
  EXPECT_NEAR(c.penetration_m, 0.001, 1e-15);
  EXPECT_EQ(c.normal_P, Eigen::Vector3d::UnitZ());
  EXPECT_TRUE(c.point_P.isApprox(Eigen::Vector3d(0.05, -0.03, kH)));
}

TEST(SphereDiskContact, BelowTheFacePushesDown) {
  const DiskContact c = sphere_disk_contact({0.0, 0.1, -(kH + kR + 0.003)}, kR, kD, kH);
  EXPECT_NEAR(c.penetration_m, -0.003, 1e-15);
  EXPECT_EQ(c.normal_P, -Eigen::Vector3d::UnitZ());
}

TEST(SphereDiskContact, BesideTheRimUsesTheEdge) {
  // Diagonally off the top edge at x = D: the closest point is the edge itself.
  const Eigen::Vector3d centre(kD + 0.01, 0.0, kH + 0.01);
  const DiskContact c = sphere_disk_contact(centre, kR, kD, kH);
  EXPECT_NEAR(c.penetration_m, kR - std::sqrt(2.0) * 0.01, 1e-15);
  EXPECT_TRUE(c.point_P.isApprox(Eigen::Vector3d(kD, 0.0, kH)));
  EXPECT_TRUE(c.normal_P.isApprox(Eigen::Vector3d(1, 0, 1).normalized()));
  // Level with the rim: the side of the cylinder.
  const DiskContact side = sphere_disk_contact({0.0, -(kD + 0.015), 0.001}, kR, kD, kH);
  EXPECT_NEAR(side.penetration_m, 0.005, 1e-15);
  EXPECT_TRUE(side.normal_P.isApprox(-Eigen::Vector3d::UnitY()));
}

TEST(SphereDiskContact, CentreInsideTheDiskIsPushedOutTheNearestWay) {
  const DiskContact up = sphere_disk_contact({0.0, 0.0, 0.001}, kR, kD, kH);
  EXPECT_EQ(up.normal_P, Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(up.penetration_m, kR + kH - 0.001, 1e-15);
  const DiskContact rim = sphere_disk_contact({kD - 0.001, 0.0, 0.0}, kR, kD, kH);
  EXPECT_TRUE(rim.normal_P.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(rim.penetration_m, kR + 0.001, 1e-15);
  // Penetration is continuous across the face.
  const double below = sphere_disk_contact({0.0, 0.0, kH - 1e-9}, kR, kD, kH).penetration_m;
  const double above = sphere_disk_contact({0.0, 0.0, kH + 1e-9}, kR, kD, kH).penetration_m;
  EXPECT_NEAR(below, above, 3e-9);
}

TEST(ContactRestitution, OneSidedIsAboveTwoSidedAndMonotone) {
  constexpr double kPi = 3.14159265358979323846;
  EXPECT_NEAR(one_sided_restitution(0.0), 1.0, 1e-12);
  double previous = 1.0;
  for (double z = 0.01; z < 0.99; z += 0.01) {
    const double e = one_sided_restitution(z);
    const double two_sided = std::exp(-z * kPi / std::sqrt(1 - z * z));
    EXPECT_LT(e, previous) << z;
    EXPECT_GE(e, two_sided - 1e-12) << z;
    previous = e;
  }
}

TEST(ContactRestitution, DampingRatioRoundTrips) {
  for (double e : {0.3, 0.6, 0.85, 0.95}) {
    EXPECT_NEAR(one_sided_restitution(damping_ratio_for_restitution(e)), e, 1e-12) << e;
  }
  EXPECT_EQ(damping_ratio_for_restitution(1.0), 0.0);
}

}  // namespace
}  // namespace juggler::sim
