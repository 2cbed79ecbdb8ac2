// The posture tool: its dynamics against the plant's engine, its linear program, the home pose's
// figure of docs/results.md, and that the search finds a posture worth moving to.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "juggler/cfg/config.hpp"
#include "juggler/core/ik.hpp"
#include "juggler/posture/posture.hpp"
#include "juggler/sim/deployment.hpp"
#include "juggler/sim/plant.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::posture {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// The iiwa 7 as the model file had it before issue 19: Drake's iiwa 14 acceleration limits and
/// the paper's start pose as home.
core::RobotModel iiwa7_as_before() {
  core::RobotModel m = testing::shipped_model("iiwa7");
  const double old_limits[] = {8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72};
  for (int j = 0; j < core::kJoints; ++j)
    m.joints[static_cast<std::size_t>(j)].qdd_max_rad_s2 = old_limits[j];
  m.q_home_rad << 0.0, kPi / 3, 0.0, -kPi / 2, 0.0, -kPi / 3, 0.0;
  return m;
}

TEST(PostureDynamics, AgreesWithThePlantEngine) {
  const core::RobotModel model = testing::shipped_model("iiwa7");
  const core::Kinematics kin(model);
  const sim::Plant plant(model, sim::Scenario{}, 0.001, model.q_home_rad);
  std::mt19937_64 rng(11);
  for (int n = 0; n < 50; ++n) {
    Vec7 q;
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& j = model.joints[static_cast<std::size_t>(i)];
      q[i] = std::uniform_real_distribution<double>(j.q_min_rad, j.q_max_rad)(rng);
    }
    const Dynamics d = rigid_body_dynamics(model, kin, q);
    ASSERT_LT((d.M - plant.engine_mass_matrix(q)).cwiseAbs().maxCoeff(), 1e-9) << "config " << n;
    ASSERT_LT((d.holding_torque_Nm - plant.engine_holding_torque(q)).cwiseAbs().maxCoeff(), 1e-9)
        << "config " << n;
  }
}

TEST(PostureLp, SolvesASmallProgram) {
  // max x + y subject to x + 2y <= 4, 3x + y <= 6, -x <= 1, -y <= 1: optimum (1.6, 1.2).
  Eigen::MatrixXd A(4, 2);
  A << 1, 2, 3, 1, -1, 0, 0, -1;
  Eigen::VectorXd b(4);
  b << 4, 6, 1, 1;
  const LpResult r = maximise(Eigen::Vector2d(1, 1), A, b);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.value, 2.8, 1e-12);
  EXPECT_NEAR(r.x[0], 1.6, 1e-12);
  EXPECT_NEAR(r.x[1], 1.2, 1e-12);
  // Free variables: max -x subject to x >= -1 and x <= 3 reaches x = -1.
  Eigen::MatrixXd B(2, 1);
  B << -1, 1;
  const LpResult s = maximise(Eigen::VectorXd::Constant(1, -1.0), B, Eigen::Vector2d(1, 3));
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.x[0], -1.0, 1e-12);
  // Unbounded.
  EXPECT_FALSE(maximise(Eigen::VectorXd::Constant(1, 1.0), Eigen::MatrixXd::Constant(1, 1, -1.0),
                        Eigen::VectorXd::Constant(1, 1.0))
                   .ok);
}

// docs/results.md's figure, as DifferentialIk.TheVerticalAccelerationAtHomeBoundsTheRestitution
// computes it by a grid: at the paper's start pose, with the model's old limits and the torque
// rows left out, a = 3.95 m/s^2, A2 binding.
TEST(PostureCapacity, ReproducesTheOldHomeFigureWithTheBoxAlone) {
  const core::RobotModel m = iiwa7_as_before();
  const core::Kinematics kin(m);
  CapacityOptions box;
  box.torque_rows = false;
  const Capacity c = vertical_capacity(m, kin, m.q_home_rad, box);
  ASSERT_TRUE(c.feasible);
  EXPECT_NEAR(c.a_mps2, 3.95, 0.01);
  EXPECT_NEAR(c.up_mps2, c.down_mps2, 1e-9);  // no gravity in the box: symmetric
  EXPECT_NE(c.binding.find("A2 qdd"), std::string::npos) << c.binding;
  EXPECT_NEAR(restitution_floor(c.a_mps2), 0.665, 0.001);
  // With the torque rows gravity makes it asymmetric and can only lower it.
  const Capacity t = vertical_capacity(m, kin, m.q_home_rad);
  ASSERT_TRUE(t.feasible);
  EXPECT_LE(t.a_mps2, c.a_mps2 + 1e-9);
}

TEST(PostureCapacity, TheEffectiveVerticalMassAtTheOldHome) {
  const core::RobotModel m = iiwa7_as_before();
  const core::Kinematics kin(m);
  const Capacity c = vertical_capacity(m, kin, m.q_home_rad);
  // The figure (0.83 kg) from the same model: the plant's give to a ball.
  EXPECT_NEAR(c.effective_mass_kg, 0.83, 0.05);
}

// The tilt lever's sizing (issue 19 point 3): freeing the tilt rows within a cap C on the
// paddle's tilt acceleration. C = 0 is the held-tilt program; the free program tends to it as
// C -> 0; a grows with C, unbounded C the most.
TEST(PostureCapacity, TheTiltLeverGrowsWithItsCapFromTheHeldFigure) {
  const core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  const Capacity held = vertical_capacity(m, kin, m.q_home_rad);
  ASSERT_TRUE(held.feasible);
  CapacityOptions o;
  o.tilt_accel_max_rad_s2 = 0.0;
  EXPECT_DOUBLE_EQ(vertical_capacity(m, kin, m.q_home_rad, o).a_mps2, held.a_mps2);
  EXPECT_TRUE(held.tilt_direction.isZero());
  o.tilt_accel_max_rad_s2 = 1e-9;  // the free program with a vanishing cap
  EXPECT_NEAR(vertical_capacity(m, kin, m.q_home_rad, o).a_mps2, held.a_mps2, 1e-6);
  double last = held.a_mps2;
  for (const double cap : {0.5, 2.0, 5.0, 10.0, 20.0, std::numeric_limits<double>::infinity()}) {
    o.tilt_accel_max_rad_s2 = cap;
    const Capacity c = vertical_capacity(m, kin, m.q_home_rad, o);
    ASSERT_TRUE(c.feasible) << cap;
    EXPECT_GE(c.a_mps2, last - 1e-9) << cap;
    // The optimum's tilt motion stays inside the cap and the rest of the task (x, y) is held.
    core::PaddleKinematics pk;
    kin.paddle(m.q_home_rad, pk);
    const Eigen::Vector3d v = pk.J.topRows<3>() * c.direction;
    EXPECT_NEAR(v.z(), 1.0, 1e-9);
    EXPECT_NEAR(v.head<2>().norm(), 0.0, 1e-9);
    EXPECT_LE(c.tilt_direction.cwiseAbs().maxCoeff() * c.a_mps2, cap * (1.0 + 1e-9)) << cap;
    // The held speed figure does not move with the lever.
    EXPECT_DOUBLE_EQ(c.velocity_mps, held.velocity_mps);
    last = c.a_mps2;
  }
  EXPECT_GT(last, 1.5 * held.a_mps2);  // the free tilts: 13.2 against 7.4 m/s^2 at this home
}

TEST(PostureProject, PullsASeedOntoTheTask) {
  const core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  Vec7 seed;
  seed << 0.1, 1.2, 0.3, -1.4, 0.2, -0.6, 0.1;
  const std::optional<Vec7> q = project(m, kin, seed, Eigen::Vector2d(0.88, 0.0), 0.3);
  ASSERT_TRUE(q);
  core::PaddleKinematics pk;
  kin.paddle(*q, pk);
  EXPECT_NEAR(pk.W_T_paddle.translation().x(), 0.88, 1e-9);
  EXPECT_NEAR(pk.W_T_paddle.translation().y(), 0.0, 1e-9);
  EXPECT_NEAR(pk.W_T_paddle.translation().z(), 0.3, 1e-9);
  EXPECT_NEAR(pk.W_T_paddle.linear().col(2).z(), 1.0, 1e-9);  // face up
}

TEST(PostureFile, TheHomeLineAndItsCommentAreReplaced) {
  const std::string text =
      "name: x\n# paddle\npaddle: {}\n# old comment\n# second line\nhome_q_rad: [0, 0, 0, 0, 0, 0, "
      "0]\n"
      "# after\n";
  Vec7 q;
  q << 0.5, 1, 0, -1, 0, 0.25, 0;
  const std::string out = with_home_pose(text, q, "new\ncomment");
  EXPECT_EQ(out,
            "name: x\n# paddle\npaddle: {}\n# new\n# comment\nhome_q_rad: [0.5, 1, 0, -1, 0, 0.25, "
            "0]\n# after\n");
  EXPECT_THROW((void)with_home_pose("name: x\n", q, ""), std::runtime_error);
}

// Acceptance 1 of issue 19: under the honest limits (the model file's) and with the torque rows,
// the search finds a posture with at least twice the capacity of the paper's start pose, both
// judged the same way (over the stroke, the joint margins, the capsules).
TEST(PostureSearch, FindsAtLeastTwiceThePaperPosesCapacity) {
  core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  SearchOptions o;
  o.table = 3;
  o.refine = 2;
  Vec7 paper;
  paper << 0.0, kPi / 3, 0.0, -kPi / 2, 0.0, -kPi / 3, 0.0;
  const Candidate home = evaluate(m, kin, paper, o);
  ASSERT_TRUE(home.rejected.empty()) << home.rejected;
  const SearchResult r = search(m, o);
  ASSERT_FALSE(r.best.empty());
  EXPECT_GE(r.best.front().a_mps2, 2.0 * home.a_mps2)
      << "home " << home.a_mps2 << ", best " << r.best.front().a_mps2;
  EXPECT_TRUE(r.best.front().rejected.empty());
}

// The second figure (`inward_mps2`, `juggler posture --min-inward`): the horizontal paddle
// acceleration toward the base, z and both tilts held, is the same program along another task
// direction; a search that asks for more of it than the best stroke posture has picks another.
TEST(PostureSearch, TheInwardFigureAndItsFloor) {
  core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  SearchOptions o;
  o.table = 1;
  o.refine = 1;
  const Candidate home = figures(m, kin, m.q_home_rad, o);
  ASSERT_TRUE(home.rejected.empty()) << home.rejected;
  EXPECT_GT(home.inward_mps2, 1.0);
  CapacityOptions across = o.capacity;
  across.task_direction << 1.0, 0.0, 0.0, 0.0, 0.0;  // the axis lies on +x: radial is x
  EXPECT_NEAR(vertical_capacity(m, kin, m.q_home_rad, across).a_mps2, home.inward_mps2, 1e-9);
  o.min_inward_mps2 = home.inward_mps2 + 0.5;
  const SearchResult r = search(m, o);
  ASSERT_FALSE(r.best.empty());
  EXPECT_GE(r.best.front().inward_mps2, o.min_inward_mps2);
  EXPECT_LT(r.best.front().a_mps2, home.a_mps2 + 1e-6);  // the stroke pays for it, if at all
}

TEST(PostureIntercept, TheEarliestTimeIsEachJointsBangAtItsLimits) {
  EXPECT_DOUBLE_EQ(earliest_time_s(0.0, 2.0, 10.0), 0.0);
  EXPECT_DOUBLE_EQ(earliest_time_s(-0.05, 2.0, 10.0), 0.1);  // accelerating all the way
  EXPECT_DOUBLE_EQ(earliest_time_s(0.2, 2.0, 10.0), 0.2);    // reaches 2 rad/s just there
  EXPECT_DOUBLE_EQ(earliest_time_s(1.2, 2.0, 10.0), 0.7);    // then 0.5 s at the limit
}

TEST(PostureIntercept, TheModelsInterceptPostureIsTheToolsAnswer) {
  // cfg/robots/iiwa7.yaml's intercept_q_rad is what `juggler posture --intercept 0.59,0,0.16`
  // printed: face up with the paddle centre there, inside the IK's margins, reached from home
  // in 0.381 s at the slowest joint's limits, and the search finds it again.
  const core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  ASSERT_TRUE(m.has_intercept_posture);
  core::PaddleKinematics pk;
  kin.paddle(m.q_intercept_rad, pk);
  EXPECT_LT((pk.W_T_paddle.translation() - core::Vec3(0.59, 0.0, 0.16)).norm(), 1e-6);
  EXPECT_GT(pk.W_T_paddle.linear().col(2).z(), 1.0 - 1e-9);
  const double margin = core::IkParams{}.position_margin_rad;  // what the tool uses
  const std::optional<Arrival> a =
      earliest_posture(m, kin, m.q_home_rad, {0.59, 0.0}, 0.16, margin, 4000, 1);
  ASSERT_TRUE(a.has_value());
  EXPECT_LT((a->q_rad - m.q_intercept_rad).norm(), 1e-6);
  EXPECT_NEAR(a->time_s, 0.381, 0.0005);
  // From home's own branch (no spread) the posture there is outside the margins: A6 past its band.
  EXPECT_FALSE(earliest_posture(m, kin, m.q_home_rad, {0.59, 0.0}, 0.16, margin, 1, 1));
}

// The IK's stroke synergy (ik.stroke_synergy, on by default): at the home posture a vertical
// paddle speed moves the joints along the LP's optimum, so the vertical acceleration the IK can
// command before its first joint meets its acceleration limit is the posture's capacity, not the
// minimum-norm solution's; the rest of the task stays held.
TEST(PostureSynergy, TheIkReachesTheCapacityAndHoldsTheTask) {
  const core::RobotModel m = testing::shipped_model("iiwa7");
  const core::Kinematics kin(m);
  const Capacity c = vertical_capacity(m, kin, m.q_home_rad);
  ASSERT_TRUE(c.feasible);
  core::PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  Vec7 limit;
  for (int j = 0; j < core::kJoints; ++j)
    limit[j] = m.joints[static_cast<std::size_t>(j)].qdd_max_rad_s2;
  core::Vec5 up;
  up << 0.0, 0.0, 1.0, 0.0, 0.0;
  core::IkParams plain;
  core::IkParams synergy;
  synergy.stroke_direction = c.direction;
  const Vec7 qd_plain = core::DifferentialIk(m, plain).solve(up, pk.J, m.q_home_rad);
  const Vec7 qd_synergy = core::DifferentialIk(m, synergy).solve(up, pk.J, m.q_home_rad);
  const auto reach = [&](const Vec7& qd) {
    return 1.0 / (qd.array() / limit.array()).abs().maxCoeff();
  };
  EXPECT_NEAR(reach(qd_plain), c.minimum_norm_mps2, 0.05 * c.minimum_norm_mps2);
  EXPECT_NEAR(reach(qd_synergy), c.a_mps2, 0.02 * c.a_mps2);
  EXPECT_GT(reach(qd_synergy), 1.5 * reach(qd_plain));
  const Eigen::Matrix<double, 5, core::kJoints> J5 = pk.J.topRows<5>();
  EXPECT_LT((J5 * qd_synergy - up).norm(), 2e-3);  // the damped IK's own error
  EXPECT_LT((J5 * qd_synergy - up).norm(), 2.0 * (J5 * qd_plain - up).norm() + 1e-9);
}

TEST(PostureSynergy, TheConfigLoaderSetsItUnlessSwitchedOff) {
  const std::string sim = std::string(JUGGLER_SOURCE_DIR) + "/cfg/sim.yaml";
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  const cfg::Config on = cfg::load_config(sim, {}, registry);
  const core::Kinematics kin(on.robot);
  EXPECT_TRUE(on.ik.stroke_direction.isApprox(
      vertical_capacity(on.robot, kin, on.robot.q_home_rad).direction, 1e-12));
  EXPECT_TRUE(
      cfg::load_config(sim, {"ik.stroke_synergy=false"}, registry).ik.stroke_direction.isZero());
  EXPECT_TRUE(
      cfg::load_config(sim, {"ik.mode=pseudo_inverse"}, registry).ik.stroke_direction.isZero());
}

// With law.tilt_lever the loader moves the synergy to the LP's optimum with the tilts free
// within the lever's cap and hands the law the tilt that motion carries; off (the default), the
// law gets none.
TEST(PostureSynergy, TheTiltLeverTakesTheFreeTiltMotion) {
  const std::string sim = std::string(JUGGLER_SOURCE_DIR) + "/cfg/sim.yaml";
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  const cfg::Config off = cfg::load_config(sim, {}, registry);
  EXPECT_FALSE(off.law.tilt_lever);
  EXPECT_TRUE(off.law.tilt_lever_rate_per_mps.isZero());
  const cfg::Config on =
      cfg::load_config(sim, {"law.tilt_lever=true", "law.tilt_lever_accel_max_rad_s2=5"}, registry);
  const core::Kinematics kin(on.robot);
  CapacityOptions o;
  o.tilt_accel_max_rad_s2 = 5.0;
  const Capacity free = vertical_capacity(on.robot, kin, on.robot.q_home_rad, o);
  EXPECT_TRUE(on.ik.stroke_direction.isApprox(free.direction, 1e-12));
  EXPECT_TRUE(on.law.tilt_lever_rate_per_mps.isApprox(free.tilt_direction, 1e-12));
  EXPECT_GT(free.a_mps2, vertical_capacity(on.robot, kin, on.robot.q_home_rad).a_mps2);
}

}  // namespace
}  // namespace juggler::posture
