// The core's forward kinematics and paddle Jacobian against the Simbody plant built from the
// same model file: two independent implementations of the same chain.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "juggler/core/kinematics.hpp"
#include "juggler/sim/plant.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::sim {
namespace {

void expect_core_matches_simbody(const std::string& robot) {
  const core::RobotModel model = testing::shipped_model(robot);
  const Plant plant(model, Scenario{}, 0.001, model.q_home_rad);
  const core::Kinematics kin(model);
  std::mt19937_64 rng(42);
  double worst_p = 0.0, worst_R = 0.0, worst_J = 0.0;
  for (int n = 0; n < 1000; ++n) {
    core::Vec7 q;
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.q_min_rad, j.q_max_rad)(rng);
    }
    core::PaddleKinematics mine;
    kin.paddle(q, mine);
    const core::PaddleKinematics ref = plant.simbody_paddle_kinematics(q);
    const double dp = (mine.W_T_paddle.translation() - ref.W_T_paddle.translation()).norm();
    const double dR = (mine.W_T_paddle.linear() - ref.W_T_paddle.linear()).cwiseAbs().maxCoeff();
    const double dJ = (mine.J - ref.J).cwiseAbs().maxCoeff();
    worst_p = std::max(worst_p, dp);
    worst_R = std::max(worst_R, dR);
    worst_J = std::max(worst_J, dJ);
    ASSERT_LT(dp, 1e-9) << robot << " config " << n;
    ASSERT_LT(dR, 1e-9) << robot << " config " << n;
    ASSERT_LT(dJ, 1e-9) << robot << " config " << n << "\ncore\n" << mine.J << "\nsimbody\n" << ref.J;
  }
  std::printf("[ %s ] worst |dp| %.2e m, |dR| %.2e, |dJ| %.2e over 1000 configs\n", robot.c_str(),
              worst_p, worst_R, worst_J);
}

TEST(SimKinematics, CoreMatchesSimbodyIiwa7) { expect_core_matches_simbody("iiwa7"); }
TEST(SimKinematics, CoreMatchesSimbodyIiwa14) { expect_core_matches_simbody("iiwa14"); }

TEST(SimKinematics, HomePosePutsIiwa7PaddleAtPaperStartFaceUp) {
  const core::RobotModel model = testing::shipped_model("iiwa7");
  const Plant plant(model, Scenario{}, 0.001, model.q_home_rad);
  const Eigen::Isometry3d& T = plant.truth().W_T_paddle;
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d normal = T.linear().col(2);
  std::printf("[ iiwa7 home ] paddle centre (%.4f, %.4f, %.4f) m, normal (%.4f, %.4f, %.4f)\n",
              p.x(), p.y(), p.z(), normal.x(), normal.y(), normal.z());
  EXPECT_LT((p - Eigen::Vector3d(0.876, 0.0, 0.194)).norm(), 0.005);
  EXPECT_GT(normal.z(), 0.9999);
  // The flange points along +x at home: link-7 z is the paddle frame's x.
  EXPECT_GT(T.linear().col(0).x(), 0.9999);
  // The plant's own truth agrees with the scratch-state computation and the core.
  core::PaddleKinematics mine;
  core::Kinematics(model).paddle(model.q_home_rad, mine);
  EXPECT_LT((mine.W_T_paddle.translation() - p).norm(), 1e-9);
}

}  // namespace
}  // namespace juggler::sim
