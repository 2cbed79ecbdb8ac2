// Differential IK and the joint limiter: accuracy away from singularities, bounded near them,
// and commands that are always finite and inside every limit.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <random>

#include "juggler/core/ik.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

RobotModel iiwa7() { return testing::shipped_model("iiwa7"); }

Eigen::Matrix<double, 5, kJoints> rows5(const Jacobian& J) {
  Eigen::Matrix<double, 5, kJoints> J5;
  J5 << J.topRows<5>();
  return J5;
}

TEST(DifferentialIk, RealisesTheTaskAtHome) {
  const RobotModel m = iiwa7();
  IkParams p;
  const DifferentialIk ik(m, p);
  const Kinematics kin(m);
  PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  Vec5 task;
  task << 0.3, -0.2, 1.0, 0.5, -0.4;
  const Vec7 qd = ik.solve(task, pk.J, m.q_home_rad);
  EXPECT_LT((rows5(pk.J) * qd - task).norm() / task.norm(), 0.01);
}

// The figure behind docs/results.md "unknown-ball and the arm's acceleration": the largest
// vertical paddle acceleration at home with the rest of the task (x, y, both tilts) held, each
// joint within its acceleration limit, is 3.95 m/s^2 with the shoulder (A2) binding; a periodic
// stroke so limited sustains a juggle only for a restitution e >= (2g - a) / (2g + a) = 0.665.
// Measured at the paper's start pose with the model file's limits before issue 19 (Drake's iiwa 14
// values); PostureCapacity.ReproducesTheOldHomeFigureWithTheBoxAlone solves the same program
// exactly, and docs/posture.md has the figures at the posture and limits shipped now.
TEST(DifferentialIk, TheVerticalAccelerationAtHomeBoundsTheRestitution) {
  RobotModel m = iiwa7();
  const double old_limits[] = {8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72};
  for (int j = 0; j < kJoints; ++j)
    m.joints[static_cast<std::size_t>(j)].qdd_max_rad_s2 = old_limits[j];
  m.q_home_rad << 0.0, 1.0471975511965976, 0.0, -1.5707963267948966, 0.0, -1.0471975511965976, 0.0;
  const Kinematics kin(m);
  PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  Vec7 limit;
  for (int i = 0; i < kJoints; ++i) limit[i] = m.joints[static_cast<std::size_t>(i)].qdd_max_rad_s2;
  // qdd = diag(limit) y: the task row z at 1 m/s^2, the others 0; minimise max |y_i| over the
  // two-dimensional nullspace (a shrinking grid; the function is convex).
  const Eigen::Matrix<double, 5, kJoints> Js = rows5(pk.J) * limit.asDiagonal();
  Vec5 unit_z;
  unit_z << 0.0, 0.0, 1.0, 0.0, 0.0;
  const Vec7 y0 = Js.transpose() * (Js * Js.transpose()).ldlt().solve(unit_z);
  const Eigen::MatrixXd N = Eigen::FullPivLU<Eigen::Matrix<double, 5, kJoints>>(Js).kernel();
  ASSERT_EQ(N.cols(), 2);
  Vec7 best = y0;
  double c0 = 0.0, c1 = 0.0, span = 5.0 * y0.cwiseAbs().maxCoeff();
  for (int round = 0; round < 40; ++round, span *= 0.5) {
    double b0 = c0, b1 = c1;
    for (int i = -10; i <= 10; ++i) {
      for (int j = -10; j <= 10; ++j) {
        const double z0 = c0 + span * i / 10.0, z1 = c1 + span * j / 10.0;
        const Vec7 y = y0 + N.col(0) * z0 + N.col(1) * z1;
        if (y.cwiseAbs().maxCoeff() < best.cwiseAbs().maxCoeff()) {
          best = y;
          b0 = z0;
          b1 = z1;
        }
      }
    }
    c0 = b0;
    c1 = b1;
  }
  const double a_mps2 = 1.0 / best.cwiseAbs().maxCoeff();
  EXPECT_NEAR(a_mps2, 3.95, 0.01);
  int binding = 0;
  (void)best.cwiseAbs().maxCoeff(&binding);
  EXPECT_EQ(binding, 1) << "A2 binds";
  const double g = 9.81;
  EXPECT_NEAR((2.0 * g - a_mps2) / (2.0 * g + a_mps2), 0.665, 0.001);
}

TEST(DifferentialIk, NullspaceMovesTowardHomeWithoutMovingThePaddle) {
  const RobotModel m = iiwa7();
  const DifferentialIk ik(m, IkParams{});
  const Kinematics kin(m);
  Vec7 q = m.q_home_rad;
  q[0] += 0.2;
  q[2] -= 0.3;
  PaddleKinematics pk;
  kin.paddle(q, pk);
  const Vec7 qd = ik.solve(Vec5::Zero(), pk.J, q);
  EXPECT_LT((rows5(pk.J) * qd).norm(), 1e-2 * qd.norm());
  EXPECT_LT((q + 0.01 * qd - m.q_home_rad).norm(), (q - m.q_home_rad).norm());
}

TEST(DifferentialIk, TheNullspaceTargetAndGainAreTheCallers) {
  // solve(task, J, q) is solve(task, J, q, home, K_null); another target moves the joints toward
  // it, the task as before.
  const RobotModel m = iiwa7();
  const IkParams params;
  const DifferentialIk ik(m, params);
  const Kinematics kin(m);
  const Vec7 q = m.q_home_rad;
  PaddleKinematics pk;
  kin.paddle(q, pk);
  Vec5 task;
  task << -0.5, 0.1, -0.2, 0.0, 0.0;
  EXPECT_EQ(ik.solve(task, pk.J, q), ik.solve(task, pk.J, q, m.q_home_rad, params.K_null));
  ASSERT_TRUE(m.has_intercept_posture);
  const Vec7 toward = ik.solve(Vec5::Zero(), pk.J, q, m.q_intercept_rad, 20.0);
  EXPECT_LT((rows5(pk.J) * toward).norm(), 1e-2 * toward.norm());  // self-motion only
  EXPECT_LT((q + 0.001 * toward - m.q_intercept_rad).norm(), (q - m.q_intercept_rad).norm());
  const Vec7 with = ik.solve(task, pk.J, q, m.q_intercept_rad, 20.0);
  EXPECT_LT((rows5(pk.J) * with - task).norm(), 0.05 * task.norm());
}

TEST(DifferentialIk, StaysBoundedNearASingularity) {
  const RobotModel m = iiwa7();
  const DifferentialIk ik(m, IkParams{});
  const Kinematics kin(m);
  Vec7 q = Vec7::Zero();  // arm stretched straight up, elbow bent by a hair
  q[1] = 0.002;
  q[3] = -0.004;
  PaddleKinematics pk;
  kin.paddle(q, pk);
  EXPECT_LT(DifferentialIk::manipulability(pk.J), IkParams{}.manipulability_min);
  Vec5 task;
  task << 0.0, 0.0, 1.0, 0.0, 0.0;  // along the stretched arm: almost out of reach
  const Vec7 qd = ik.solve(task, pk.J, q);
  EXPECT_TRUE(qd.allFinite());
  EXPECT_LT(qd.norm(), 20.0);
  // The undamped pseudo-inverse of the paper's code asks for far more.
  const auto J5 = rows5(pk.J);
  const Vec7 pinv = J5.transpose() * (J5 * J5.transpose()).inverse() * task;
  EXPECT_GT(pinv.norm(), 10.0 * qd.norm());
}

// `ik.mode: pseudo_inverse`, the paper code's IK: the task exactly, with the minimum-norm joint
// velocity (no nullspace term), undamped near a singularity and non-finite at one.
TEST(DifferentialIk, PseudoInverseIsExactMinimumNormAndUndamped) {
  const RobotModel m = iiwa7();
  IkParams p;
  p.mode = IkMode::kPseudoInverse;
  const DifferentialIk ik(m, p);
  const Kinematics kin(m);
  Vec7 q = m.q_home_rad;
  q[0] += 0.2;  // away from home: the damped mode's nullspace pull would act here
  PaddleKinematics pk;
  kin.paddle(q, pk);
  Vec5 task;
  task << 0.3, -0.2, 1.0, 0.5, -0.4;
  const auto J5 = rows5(pk.J);
  const Vec7 qd = ik.solve(task, pk.J, q);
  EXPECT_LT((J5 * qd - task).norm(), 1e-9 * task.norm());
  const Vec7 min_norm = J5.transpose() * (J5 * J5.transpose()).inverse() * task;
  EXPECT_LT((qd - min_norm).norm(), 1e-9 * min_norm.norm());
  EXPECT_LT((ik.solve(Vec5::Zero(), pk.J, q)).norm(), 1e-12);  // no drift toward home

  Vec7 qs = Vec7::Zero();  // near the stretched singularity, as StaysBoundedNearASingularity
  qs[1] = 0.002;
  qs[3] = -0.004;
  kin.paddle(qs, pk);
  Vec5 up;
  up << 0.0, 0.0, 1.0, 0.0, 0.0;
  const Vec7 fast = ik.solve(up, pk.J, qs);
  EXPECT_GT(fast.norm(), 10.0 * DifferentialIk(m, IkParams{}).solve(up, pk.J, qs).norm());
  EXPECT_FALSE(ik.solve(up, Jacobian::Zero(), qs).allFinite());  // rank 0: no solution
}

// The saturation step (ik.saturation): a joint the solve drives out of the limiter's box is held
// at the edge, and the others carry its share, so the task is still met (7 joints, 5 task rows:
// two can be held and the rest still spans the task) where the limiter alone would scale the
// whole command, paddle included, down to what the held joint allows.
TEST(DifferentialIk, SaturationHandsAHeldJointsShareToTheOthers) {
  const RobotModel m = iiwa7();
  const IkParams p;
  ASSERT_TRUE(p.saturation);  // on by default
  const DifferentialIk ik(m, p);
  const Kinematics kin(m);
  PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  Vec5 task;
  task << -0.6, 0.1, -0.4, 0.0, 0.0;  // toward the base and down, face up held
  const Vec7 qd = ik.solve(task, pk.J, m.q_home_rad);
  for (int held = 0; held < kJoints; ++held) {
    if (std::abs(qd[held]) < 1e-3) continue;
    // A box that admits only a fifth of this joint's speed, the others free.
    Vec7 lo = Vec7::Constant(-10.0), hi = Vec7::Constant(10.0);
    (qd[held] > 0 ? hi : lo)[held] = 0.2 * qd[held];
    const Vec7 out = ik.saturate(qd, pk.J, lo, hi);
    EXPECT_NEAR(out[held], 0.2 * qd[held], 1e-12) << "A" << held + 1;
    // The task met as the solve met it, within the damping's give when one joint fewer carries
    // it (at most 5 %; scaling the whole command into the box would lose 80 %).
    const double lost = (rows5(pk.J) * (out - qd)).norm() / (rows5(pk.J) * qd).norm();
    EXPECT_LT(lost, 0.05) << "A" << held + 1;
    EXPECT_TRUE(((out.array() >= lo.array()) && (out.array() <= hi.array())).all());
  }
  // Inside the box: unchanged.
  EXPECT_EQ(ik.saturate(qd, pk.J, Vec7::Constant(-10.0), Vec7::Constant(10.0)), qd);
}

TEST(DifferentialIk, SaturationOffOrInThePapersModeLeavesTheCommandAlone) {
  const RobotModel m = iiwa7();
  const Kinematics kin(m);
  PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  Vec7 qd;
  qd << 0.5, -0.4, 0.3, 0.2, -0.1, 0.6, 0.0;
  const Vec7 lo = Vec7::Constant(-0.1), hi = Vec7::Constant(0.1);
  IkParams off;
  off.saturation = false;
  EXPECT_EQ(DifferentialIk(m, off).saturate(qd, pk.J, lo, hi), qd);
  IkParams paper;
  paper.mode = IkMode::kPseudoInverse;
  EXPECT_EQ(DifferentialIk(m, paper).saturate(qd, pk.J, lo, hi), qd);
}

// When every joint is squeezed, what the free joints cannot carry stays for the limiter: the
// result is finite, and a joint already held never leaves the box.
TEST(DifferentialIk, SaturationWithTooFewJointsLeftStaysFiniteForTheLimiter) {
  const RobotModel m = iiwa7();
  const DifferentialIk ik(m, IkParams{});
  const JointLimiter limiter(m, IkParams{});
  const Kinematics kin(m);
  PaddleKinematics pk;
  kin.paddle(m.q_home_rad, pk);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    Vec7 qd;
    for (int i = 0; i < kJoints; ++i) qd[i] = u(rng);
    const Vec7 lo = Vec7::Constant(-0.05 - 0.01 * (trial % 5)), hi = Vec7::Constant(0.05);
    const Vec7 out = ik.saturate(qd, pk.J, lo, hi);
    ASSERT_TRUE(out.allFinite());
    const LimitedCommand c = limiter.apply(m.q_home_rad, Vec7::Zero(), out, 0.001);
    EXPECT_TRUE(limiter.inside_position_limits(c.q_rad));
  }
}

// The limiter's velocity box, which the saturation step is given, is the one `apply` scales into:
// a command inside it passes the velocity stage unscaled.
TEST(JointLimiter, VelocityBoxIsWhatApplyScalesInto) {
  const RobotModel m = iiwa7();
  const JointLimiter limiter(m, IkParams{});
  Vec7 q = m.q_home_rad;
  q[5] = limiter.lower_band()[5] + 0.01;  // A6 just inside its band: its braking bound binds
  Vec7 lo, hi;
  limiter.velocity_box(q, 0.001, lo, hi);
  EXPECT_LT(-lo[5], 0.5 * limiter.velocity_limits()[5]);
  EXPECT_NEAR(hi[0], limiter.velocity_limits()[0], 1e-12);
  EXPECT_TRUE((lo.array() <= 0.0).all() && (hi.array() >= 0.0).all());
  // At rest a one-step command is acceleration-limited; from the box's edge velocity it is not
  // velocity-scaled.
  const Vec7 edge = lo;
  const LimitedCommand c = limiter.apply(q, edge, edge, 0.001);
  EXPECT_EQ(c.flags & kLimitVelocity, 0);
}

TEST(JointLimiter, ScalesTheWholeVectorToTheVelocityLimit) {
  const RobotModel m = iiwa7();
  IkParams p;
  const JointLimiter lim(m, p);
  Vec7 qd_des = Vec7::Constant(10.0);
  qd_des[3] = -5.0;
  Vec7 qd_prev = qd_des * 0.999;  // no acceleration limiting in this step
  const Vec7 qd_prev_scaled = qd_prev.cwiseProduct(Vec7::Ones());
  const double s = (lim.velocity_limits().cwiseQuotient(qd_des.cwiseAbs())).minCoeff();
  const LimitedCommand out = lim.apply(m.q_home_rad, s * qd_prev_scaled, qd_des, 0.001);
  EXPECT_TRUE(out.flags & kLimitVelocity);
  // Direction kept: out.qd is parallel to qd_des.
  EXPECT_NEAR(out.qd_rad_s.normalized().dot(qd_des.normalized()), 1.0, 1e-9);
  EXPECT_TRUE((out.qd_rad_s.cwiseAbs().array() <= lim.velocity_limits().array() + 1e-12).all());
}

TEST(JointLimiter, LimitsAccelerationAlongTheLine) {
  const RobotModel m = iiwa7();
  const JointLimiter lim(m, IkParams{});
  const Vec7 qd_des = Vec7::Constant(1.0);
  const LimitedCommand out = lim.apply(m.q_home_rad, Vec7::Zero(), qd_des, 0.001);
  EXPECT_TRUE(out.flags & kLimitAcceleration);
  const Vec7 accel = out.qd_rad_s / 0.001;
  EXPECT_TRUE((accel.cwiseAbs().array() <= lim.acceleration_limits().array() + 1e-9).all());
  EXPECT_NEAR(out.qd_rad_s.normalized().dot(qd_des.normalized()), 1.0, 1e-9);
}

TEST(JointLimiter, BrakesBeforeThePositionLimitWithTheMargin) {
  const RobotModel m = iiwa7();
  IkParams p;
  const JointLimiter lim(m, p);
  Vec7 q = m.q_home_rad;
  Vec7 qd = Vec7::Zero();
  Vec7 qd_des = Vec7::Zero();
  qd_des[1] = 10.0;  // drive A2 into its +120 deg limit
  double peak = q[1];
  for (int k = 0; k < 5000; ++k) {
    const LimitedCommand out = lim.apply(q, qd, qd_des, 0.001);
    q = out.q_rad;
    qd = out.qd_rad_s;
    peak = std::max(peak, q[1]);
  }
  EXPECT_LE(peak, m.joints[1].q_max_rad - p.position_margin_rad + 1e-9);
  EXPECT_GT(peak, m.joints[1].q_max_rad - p.position_margin_rad - 1e-3);  // it does get there
  EXPECT_NEAR(qd[1], 0.0, 1e-9);
}

TEST(JointLimiter, EveryCommandIsFiniteAndInsideTheLimits) {
  const RobotModel m = iiwa7();
  const JointLimiter lim(m, IkParams{});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> big(-100.0, 100.0);
  Vec7 q = m.q_home_rad;
  Vec7 qd = Vec7::Zero();
  for (int k = 0; k < 20000; ++k) {
    Vec7 qd_des;
    for (int i = 0; i < kJoints; ++i) qd_des[i] = big(rng);
    if (k % 97 == 0) qd_des[k % kJoints] = std::numeric_limits<double>::quiet_NaN();
    if (k % 89 == 0) qd_des[(k + 3) % kJoints] = std::numeric_limits<double>::infinity();
    const LimitedCommand out = lim.apply(q, qd, qd_des, 0.001);
    ASSERT_TRUE(out.q_rad.allFinite() && out.qd_rad_s.allFinite());
    ASSERT_TRUE(lim.inside_position_limits(out.q_rad));
    ASSERT_TRUE((out.qd_rad_s.cwiseAbs().array() <= lim.velocity_limits().array() + 1e-9).all());
    q = out.q_rad;
    qd = out.qd_rad_s;
  }
}

}  // namespace
}  // namespace juggler::core
