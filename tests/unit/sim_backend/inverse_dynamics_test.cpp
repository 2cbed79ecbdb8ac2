// The servo's recursive Newton-Euler inverse dynamics against Simbody's, on the plant built from
// the same model file: two independent implementations of the same arm.
#include "juggler/sim/inverse_dynamics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/kinematics.hpp"
#include "juggler/sim/plant.hpp"
#include "test_model.hpp"

namespace juggler::sim {
namespace {

void expect_rnea_matches_simbody(const std::string& robot) {
  const core::RobotModel model = test::load_model(robot);
  const Plant plant(model, Scenario{}, 0.001, model.q_home_rad);
  const InverseDynamics id(model);
  std::mt19937_64 rng(7);
  auto uniform = [&rng](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
  };
  double worst_rel = 0.0;
  double largest_tau = 0.0;
  for (int n = 0; n < 500; ++n) {
    core::Vec7 q, qd, qdd;
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      q[i] = uniform(j.q_min_rad, j.q_max_rad);
      qd[i] = uniform(-j.qd_max_rad_s, j.qd_max_rad_s);
      qdd[i] = uniform(-j.qdd_max_rad_s2, j.qdd_max_rad_s2);
    }
    core::Vec7 mine;
    id.torques(q, qd, qdd, mine);
    const core::Vec7 ref = plant.simbody_inverse_dynamics(q, qd, qdd);
    const double scale = ref.cwiseAbs().maxCoeff();
    const double rel = (mine - ref).cwiseAbs().maxCoeff() / scale;
    worst_rel = std::max(worst_rel, rel);
    largest_tau = std::max(largest_tau, scale);
    ASSERT_LT(rel, 1e-9) << robot << " sample " << n << "\nrnea    " << mine.transpose()
                         << "\nsimbody " << ref.transpose();
  }
  std::printf("[ %s ] RNEA vs Simbody ID, 500 samples: worst relative difference %.2e (|tau| up to %.0f N m)\n",
              robot.c_str(), worst_rel, largest_tau);
}

TEST(SimInverseDynamics, MatchesSimbodyIiwa7) { expect_rnea_matches_simbody("iiwa7"); }
TEST(SimInverseDynamics, MatchesSimbodyIiwa14) { expect_rnea_matches_simbody("iiwa14"); }

TEST(SimInverseDynamics, AtRestGivesTheStaticGravityTorque) {
  // At rest the torque only holds the weight of the links beyond each joint: tau_i = -z_i .
  // sum_k (c_k - o_i) x m_k g, from the core's link poses.
  const core::RobotModel model = test::load_model("iiwa14");
  const InverseDynamics id(model);
  const core::Kinematics kin(model);
  const std::array<LinkInertia, core::kJoints> links = plant_link_inertias(model);
  const core::Vec3 g(0.0, 0.0, -kGravity_mps2);
  std::mt19937_64 rng(3);
  for (int n = 0; n < 200; ++n) {
    core::Vec7 q;
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.q_min_rad, j.q_max_rad)(rng);
    }
    core::Vec7 expected = core::Vec7::Zero();
    for (int i = 0; i < core::kJoints; ++i) {
      const Eigen::Isometry3d joint = kin.link_pose(q, i + 1);  // joint i turns link i + 1
      const core::Vec3 z = joint.linear() * model.joints[static_cast<std::size_t>(i)].axis;
      core::Vec3 moment = core::Vec3::Zero();
      for (int k = i; k < core::kJoints; ++k) {
        const LinkInertia& L = links[static_cast<std::size_t>(k)];
        const core::Vec3 c = kin.link_pose(q, k + 1) * L.com_m;
        moment += (c - joint.translation()).cross(L.mass_kg * g);
      }
      expected[i] = -z.dot(moment);
    }
    core::Vec7 tau;
    id.torques(q, core::Vec7::Zero(), core::Vec7::Zero(), tau);
    ASSERT_LT((tau - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.cwiseAbs().maxCoeff())
        << "sample " << n << "\nrnea   " << tau.transpose() << "\nstatic " << expected.transpose();
  }
}

TEST(SimInverseDynamics, AllocatesNothing) {
  ASSERT_TRUE(core::alloc::hooked());
  ASSERT_TRUE(core::alloc::self_test());
  const core::RobotModel model = test::load_model("iiwa14");
  const InverseDynamics id(model);
  core::Vec7 tau = core::Vec7::Zero();
  const core::Vec7 qd = core::Vec7::Constant(0.5);
  const core::Vec7 qdd = core::Vec7::Constant(-2.0);
  const std::uint64_t before = core::alloc::count();
  {
    core::alloc::Scope scope;
    for (int k = 0; k < 100; ++k) id.torques(model.q_home_rad, qd, qdd, tau);
  }
  EXPECT_EQ(core::alloc::count() - before, 0u);
  EXPECT_TRUE(tau.allFinite());
}

}  // namespace
}  // namespace juggler::sim
