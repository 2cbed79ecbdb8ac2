// The paddle's reach from the base axis: computed from the model, and what the kinematics give
// when the differential IK stretches the arm outward with the paddle face up.
#include <gtest/gtest.h>

#include <cmath>

#include "juggler/core/ik.hpp"
#include "juggler/core/reach.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

// The paper's start pose (docs/results.md "paper-starts and the arm's reach" computed the reach
// for it by hand): set here, so the figures stay the paper's whatever home the model file ships.
RobotModel iiwa7_at_paper_home() {
  RobotModel m = testing::shipped_model("iiwa7");
  m.q_home_rad << 0.0, M_PI / 3.0, 0.0, -M_PI / 2.0, 0.0, -M_PI / 3.0, 0.0;
  return m;
}

TEST(PaddleReach, IsTheHandComputationForThePapersPose) {
  const PaddleReach r = paddle_reach(iiwa7_at_paper_home());
  EXPECT_NEAR(r.shoulder_z_m, 0.3405, 1e-9);
  EXPECT_NEAR(r.shoulder_r_m, 0.0, 1e-9);
  EXPECT_NEAR(r.arm_m, 0.3995 + 0.3995, 1e-6);  // upper arm + forearm, A4 straight
  EXPECT_NEAR(r.wrist_out_m, 0.0805 + 0.25, 1e-9);
  EXPECT_NEAR(r.wrist_up_m, 0.0, 1e-9);
  EXPECT_NEAR(r.home_z_m, 0.194, 1e-3);
  // sqrt(0.799^2 - (0.3405 - 0.194)^2) + 0.3305 = 1.116 m; the rim 0.175 m further.
  EXPECT_NEAR(r.centre_m(), 1.116, 1e-3);
  EXPECT_NEAR(r.rim_m(), 1.291, 1e-3);
}

TEST(PaddleReach, FollowsTheHomePoseAndTheHeight) {
  RobotModel m = iiwa7_at_paper_home();
  const PaddleReach low = paddle_reach(m);
  m.q_home_rad[1] -= 0.2;  // the shoulder lifts the paddle
  const PaddleReach high = paddle_reach(m);
  EXPECT_GT(high.home_z_m, low.home_z_m + 0.05);
  EXPECT_NEAR(high.centre_m(), low.centre_at(high.home_z_m), 1e-9);
  // Furthest with the wrist at the shoulder's height; nothing beyond the stretched arm's sphere.
  EXPECT_NEAR(low.centre_at(0.3405), 0.799 + 0.3305, 1e-6);
  EXPECT_GT(low.centre_at(0.3405), high.centre_m());
  EXPECT_EQ(low.centre_at(0.3405 + 0.8), 0.0);
}

// Push the paddle outward along +x (or any direction), height and face-up held, with the damped
// IK and the position limits, from the model's own home pose: where it stops is the reach.
double stretched_distance(const RobotModel& m, double heading_rad) {
  IkParams p;
  p.K_null = 0.0;  // no pull toward home: let the arm stretch
  const DifferentialIk ik(m, p);
  const Kinematics kin(m);
  const PaddleReach reach = paddle_reach(m);
  Vec7 q = m.q_home_rad;
  const Vec3 out(std::cos(heading_rad), std::sin(heading_rad), 0.0);
  double farthest = 0.0;
  const double dt = 0.002;
  for (int k = 0; k < 20000; ++k) {
    PaddleKinematics pk;
    kin.paddle(q, pk);
    const Vec3 pos = pk.W_T_paddle.translation();
    const Vec3 n = pk.W_T_paddle.linear().col(2);
    const Vec2 tilt = law::tilt_of_normal(n);
    // Outward at 0.2 m/s, toward the heading's vertical plane, height and face up held.
    const Vec3 lateral = pos - pos.dot(out) * out;
    Vec5 task;
    task << 0.2 * out.head<2>() - 5.0 * lateral.head<2>(), 5.0 * (reach.home_z_m - pos.z()),
        -5.0 * tilt;
    q += ik.solve(task, pk.J, q) * dt;
    for (int i = 0; i < kJoints; ++i) {
      const Joint& j = m.joints[static_cast<std::size_t>(i)];
      q[i] = std::clamp(q[i], j.q_min_rad, j.q_max_rad);
    }
    if (std::abs(pos.z() - reach.home_z_m) < 2e-3 && tilt.norm() < 0.01) {
      farthest = std::max(farthest, pos.head<2>().norm());
    }
  }
  return farthest;
}

TEST(PaddleReach, IsWhereTheIkStopsStretchingTheArm) {
  for (const char* name : {"iiwa7", "iiwa14"}) {
    const RobotModel m = testing::shipped_model(name);
    const PaddleReach reach = paddle_reach(m);
    for (double heading : {0.0, 0.6}) {
      const double d = stretched_distance(m, heading);
      EXPECT_LT(d, reach.centre_m() + 1e-3) << name << " heading " << heading;
      EXPECT_GT(d, reach.centre_m() - 5e-3) << name << " heading " << heading;
    }
  }
}

}  // namespace
}  // namespace juggler::core
