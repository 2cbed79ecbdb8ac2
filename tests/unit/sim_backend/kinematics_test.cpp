// The core's forward kinematics and paddle Jacobian against each engine's plant built from the
// same model file (Simbody's mobilizers, MuJoCo's generated MJCF): independent implementations
// of the same chain.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "juggler/core/kinematics.hpp"
#include "juggler/sim/plant.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::sim {
namespace {

void expect_core_matches_engine(const std::string& robot, Engine engine) {
  const core::RobotModel model = testing::shipped_model(robot);
  Scenario scenario;
  scenario.engine = engine;
  const Plant plant(model, scenario, 0.001, model.q_home_rad);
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
    const core::PaddleKinematics ref = plant.engine_paddle_kinematics(q);
    const double dp = (mine.W_T_paddle.translation() - ref.W_T_paddle.translation()).norm();
    const double dR = (mine.W_T_paddle.linear() - ref.W_T_paddle.linear()).cwiseAbs().maxCoeff();
    const double dJ = (mine.J - ref.J).cwiseAbs().maxCoeff();
    worst_p = std::max(worst_p, dp);
    worst_R = std::max(worst_R, dR);
    worst_J = std::max(worst_J, dJ);
    ASSERT_LT(dp, 1e-9) << robot << " config " << n;
    ASSERT_LT(dR, 1e-9) << robot << " config " << n;
    ASSERT_LT(dJ, 1e-9) << robot << " config " << n << "\ncore\n"
                        << mine.J << "\n"
                        << to_string(engine) << "\n"
                        << ref.J;
  }
  std::printf("[ %s %s ] worst |dp| %.2e m, |dR| %.2e, |dJ| %.2e over 1000 configs\n",
              robot.c_str(), to_string(engine), worst_p, worst_R, worst_J);
}

TEST(SimKinematics, CoreMatchesSimbodyIiwa7) {
  expect_core_matches_engine("iiwa7", Engine::kSimbody);
}
TEST(SimKinematics, CoreMatchesSimbodyIiwa14) {
  expect_core_matches_engine("iiwa14", Engine::kSimbody);
}
TEST(SimKinematics, CoreMatchesMujocoIiwa7) {
  expect_core_matches_engine("iiwa7", Engine::kMujoco);
}
TEST(SimKinematics, CoreMatchesMujocoIiwa14) {
  expect_core_matches_engine("iiwa14", Engine::kMujoco);
}

class HomePose : public ::testing::TestWithParam<Engine> {};

TEST_P(HomePose, PutsIiwa7PaddleOverTheAxisFaceUp) {
  const core::RobotModel model = testing::shipped_model("iiwa7");
  Scenario scenario;
  scenario.engine = GetParam();
  const Plant plant(model, scenario, 0.001, model.q_home_rad);
  const Eigen::Isometry3d& T = plant.truth().W_T_paddle;
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d normal = T.linear().col(2);
  std::printf("[ iiwa7 home ] paddle centre (%.4f, %.4f, %.4f) m, normal (%.4f, %.4f, %.4f)\n",
              p.x(), p.y(), p.z(), normal.x(), normal.y(), normal.z());
  // The posture `juggler posture` chose (docs/posture.md): over the axis (0.88, 0), 0.348 m up.
  EXPECT_LT((p - Eigen::Vector3d(0.880, 0.0, 0.348)).norm(), 0.001);
  EXPECT_GT(normal.z(), 0.9999);
  // The plant's own truth agrees with the scratch-state computation and the core.
  core::PaddleKinematics mine;
  core::Kinematics(model).paddle(model.q_home_rad, mine);
  EXPECT_LT((mine.W_T_paddle.translation() - p).norm(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Engines, HomePose, ::testing::Values(Engine::kSimbody, Engine::kMujoco),
                         [](const ::testing::TestParamInfo<Engine>& p) {
                           return std::string(to_string(p.param));
                         });

}  // namespace
}  // namespace juggler::sim

namespace juggler::sim {
namespace {

// The two engines were given the same masses, centres of mass, inertias (the paddle lumped into
// link 7) and armature: their joint-space mass matrices (with the armature) and the torques that
// hold the arm against gravity agree at random configurations.
void expect_engines_agree_on_the_dynamics(const std::string& robot) {
  const core::RobotModel model = testing::shipped_model(robot);
  Scenario simbody;
  Scenario mujoco;
  mujoco.engine = Engine::kMujoco;
  const Plant a(model, simbody, 0.001, model.q_home_rad);
  const Plant b(model, mujoco, 0.001, model.q_home_rad);
  std::mt19937_64 rng(7);
  double worst_M = 0.0, worst_g = 0.0, largest_g = 0.0;
  for (int n = 0; n < 200; ++n) {
    core::Vec7 q;
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.q_min_rad, j.q_max_rad)(rng);
    }
    const auto Ma = a.engine_mass_matrix(q);
    const auto Mb = b.engine_mass_matrix(q);
    const core::Vec7 ga = a.engine_holding_torque(q);
    const core::Vec7 gb = b.engine_holding_torque(q);
    worst_M = std::max(worst_M, (Ma - Mb).cwiseAbs().maxCoeff());
    worst_g = std::max(worst_g, (ga - gb).cwiseAbs().maxCoeff());
    largest_g = std::max(largest_g, ga.cwiseAbs().maxCoeff());
    ASSERT_LT((Ma - Mb).cwiseAbs().maxCoeff(), 1e-9) << robot << " config " << n << "\nsimbody\n"
                                                     << Ma << "\nmujoco\n"
                                                     << Mb;
    ASSERT_LT((ga - gb).cwiseAbs().maxCoeff(), 1e-9) << robot << " config " << n;
  }
  std::printf(
      "[ %s ] simbody vs mujoco over 200 configs: worst |dM| %.2e kg m^2, |dg| %.2e N m "
      "(holding torques up to %.1f N m)\n",
      robot.c_str(), worst_M, worst_g, largest_g);
  EXPECT_GT(largest_g, 10.0);  // the comparison is not of zeros
}

TEST(SimDynamics, EnginesAgreeOnMassMatrixAndGravityIiwa7) {
  expect_engines_agree_on_the_dynamics("iiwa7");
}
TEST(SimDynamics, EnginesAgreeOnMassMatrixAndGravityIiwa14) {
  expect_engines_agree_on_the_dynamics("iiwa14");
}

}  // namespace
}  // namespace juggler::sim
