// Each equation of the paper against values computed by hand (python's math module).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "juggler/core/law.hpp"

namespace juggler::core {
namespace {

constexpr double kTol = 1e-12;

TEST(Law, Eq1XyIsFirstOrderMirror) {
  // Kp (p_B - p_P) + Kv (v_B - v_P) = 5 (0.1, -0.2) + 1 (0.3 - 0.1, 0 - 0.4)
  const Vec2 v = law::eq1_xy(5.0, 1.0, {1.0, 0.0}, {0.9, 0.2}, {0.3, 0.0}, {0.1, 0.4});
  EXPECT_NEAR(v.x(), 0.7, kTol);
  EXPECT_NEAR(v.y(), -1.4, kTol);
}

TEST(Law, Eq1XyImplicitIsFixedPointOfEq1) {
  const Vec2 pb{1.0, 0.0}, pp{0.9, 0.2}, vb{0.3, -0.1};
  const Vec2 v = law::eq1_xy_implicit(5.0, 1.0, pb, pp, vb);
  // Feeding the result back as the paddle velocity reproduces it.
  const Vec2 again = law::eq1_xy(5.0, 1.0, pb, pp, vb, v);
  EXPECT_NEAR((v - again).norm(), 0.0, kTol);
  EXPECT_NEAR(v.x(), (0.5 + 0.3) / 2.0, kTol);
}

TEST(Law, Eq1ZIsLogarithmicMirror) {
  EXPECT_NEAR(law::eq1_z(1.8, -3.0), 2.495329850015803, kTol);  // falling ball: paddle rises
  EXPECT_NEAR(law::eq1_z(1.8, 3.0), -2.495329850015803, kTol);
  EXPECT_EQ(law::eq1_z(1.8, 0.0), 0.0);
}

TEST(Law, Eq2BowlIsOneMinusCosine) {
  const Vec2 b = law::eq2_bowl(0.5, {0.2, -0.1});
  EXPECT_NEAR(b.x(), 0.009966711079379187, kTol);
  EXPECT_NEAR(b.y(), 0.0024979173609870897, kTol);
}

TEST(Law, Eq3TiltTargetPointsTowardTheAxis) {
  const Vec2 theta = law::eq3_tilt_target(0.5, {0.2, -0.1});  // (theta_x, theta_y)
  EXPECT_NEAR(theta.y(), -0.049792364815885844, kTol);        // +x offset: pitch negative
  EXPECT_NEAR(theta.x(), -0.024973980226327738, kTol);        // -y offset: roll negative
  const Vec2 on_axis = law::eq3_tilt_target(0.5, {0.0, 0.0});
  EXPECT_EQ(on_axis.x(), 0.0);
  EXPECT_EQ(on_axis.y(), 0.0);
}

TEST(Law, ZTaperClampsAtZero) {
  EXPECT_NEAR(law::z_taper({0.3, 0.4}), 0.75, kTol);
  EXPECT_EQ(law::z_taper({1.0, 0.5}), 0.0);  // the paper's max(., 0); its code went negative
}

TEST(Law, ZCapKeepsSign) {
  EXPECT_EQ(law::z_cap(3.0, 2.0), 2.0);
  EXPECT_EQ(law::z_cap(-3.0, 2.0), -2.0);
  EXPECT_EQ(law::z_cap(1.0, 2.0), 1.0);
}

TEST(Law, AlphaIsRealNotTruncated) {
  const Vec2 a = law::alpha(0.5, 10.0, {0.1, -0.2});
  EXPECT_NEAR(a.x(), 0.25, kTol);  // the original code stored this in an int array: 0
  EXPECT_NEAR(a.y(), 0.5 / 3.0, kTol);
}

TEST(Law, Algorithm1ScalesOnlyTheAxisMovingTowardTheCentre) {
  // x: ball at +0.2 moving -x (toward the axis) -> theta_y scaled by alpha_x = 0.25.
  // y: ball at +0.1 moving +y (away) -> theta_x unchanged.
  const Vec2 out = law::limit_accel({0.1, -0.2}, {0.2, 0.1}, {-0.1, 0.2}, 0.5, 10.0);
  EXPECT_NEAR(out.y(), -0.05, kTol);
  EXPECT_NEAR(out.x(), 0.1, kTol);
}

TEST(Law, TiltRateIsProportional) {
  const Vec2 w = law::tilt_rate(5.0, {0.1, 0.2}, {0.05, 0.1});
  EXPECT_NEAR(w.x(), 0.25, kTol);
  EXPECT_NEAR(w.y(), 0.5, kTol);
}

TEST(Law, TiltOfNormalInvertsTheTiltConvention) {
  const double tx = 0.1, ty = -0.2;
  const Vec3 n =
      (Eigen::AngleAxisd(ty, Vec3::UnitY()) * Eigen::AngleAxisd(tx, Vec3::UnitX())) * Vec3::UnitZ();
  const Vec2 t = law::tilt_of_normal(n);
  EXPECT_NEAR(t.x(), tx, 1e-12);
  EXPECT_NEAR(t.y(), ty, 1e-12);
}

TEST(Law, LaunchSpeedForApex) {
  EXPECT_NEAR(launch_speed_for_apex(0.5, 9.81, 0.0), 3.132091952673165, 1e-12);  // sqrt(2 g h)
  EXPECT_NEAR(launch_speed_for_apex(0.5, 9.81, 0.1312), 3.2376886600249546, 1e-12);
}

LawInput centred_input() {
  LawInput in;
  in.ball_position_m = {0.88, 0.0, 0.8};
  in.ball_velocity_mps = {0.0, 0.0, -2.0};
  in.paddle_position_m = {0.88, 0.0, 0.2};
  in.paddle_normal = Vec3::UnitZ();
  in.paddle_velocity_mps = Vec3::Zero();
  in.paddle_home_z_m = 0.2;
  return in;
}

TEST(PaddleTwist, PaperModeComposesTheEquations) {
  LawParams p;
  p.mode = LawMode::kPaper;
  LawInput in = centred_input();
  in.ball_position_m.x() = 1.08;  // 0.2 m off the axis in +x
  in.ball_velocity_mps = {0.1, 0.0, -3.0};
  const PaddleTwist t = paddle_twist(p, in, BallModel{});
  const Vec2 offset{0.2, 0.0};
  EXPECT_NEAR(t.task[0], 5.0 * 0.2 + 1.0 * 0.1, kTol);
  EXPECT_NEAR(t.task[2], law::z_cap(law::eq1_z(1.8, -3.0) * law::z_taper(offset), 2.0), kTol);
  // Moving away from the axis: Algorithm 1 leaves the pitch target alone.
  EXPECT_NEAR(t.theta_des.y(), law::eq3_tilt_target(0.5, offset).y(), kTol);
  EXPECT_NEAR(t.task[4], 5.0 * t.theta_des.y(), kTol);
  EXPECT_NEAR(t.task[3], 0.0, kTol);
}

TEST(PaddleTwist, RegulatedModeHitsForTheApexTarget) {
  LawParams p;  // regulated by default
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  const PaddleTwist t = paddle_twist(p, in, ball);
  // The ball arrives at v_in = sqrt(2^2 + 2 g 0.58); the paddle then must move at
  // u = (v_out - e v_in) / (1 + e) with v_out = sqrt(2 g 0.48): the centre, launched a radius
  // above the paddle at home, climbs to 0.5 m above it.
  const double v_in = std::sqrt(4.0 + 2.0 * 9.81 * 0.58);
  const double u = (std::sqrt(2.0 * 9.81 * 0.48) - 0.85 * v_in) / 1.85;
  EXPECT_NEAR(t.l_effective * std::log(v_in + 1.0), u, 1e-12);
  EXPECT_NEAR(t.task[2], law::eq1_z(t.l_effective, -2.0), 1e-12);
}

TEST(Law, LandingIsWhereTheFallingBallCrossesTheHeight) {
  // From 0.8 m at -2 m/s to 0.22 m: t = (-2 + sqrt(4 + 2 g 0.58)) / g.
  const law::Landing land = law::landing({1.0, 0.1, 0.8}, {0.5, -0.2, -2.0}, 0.22, 9.81);
  const double t = (-2.0 + std::sqrt(4.0 + 2.0 * 9.81 * 0.58)) / 9.81;
  EXPECT_NEAR(land.time_s, t, 1e-12);
  EXPECT_NEAR(land.point_m.x(), 1.0 + 0.5 * t, 1e-12);
  EXPECT_NEAR(land.point_m.y(), 0.1 - 0.2 * t, 1e-12);
  EXPECT_DOUBLE_EQ(law::landing({1.0, 0.1, 0.2}, {0.0, 0.0, -1.0}, 0.22, 9.81).time_s, 0.0);
}

TEST(Law, InterceptWeighsInOnlyBeyondItsRadius) {
  law::Landing land;
  land.point_m = {1.0, 0.0};
  land.time_s = 0.2;
  const law::Intercept near = law::intercept(land, {0.96, 0.0}, 0.05, 0.05);
  EXPECT_DOUBLE_EQ(near.weight, 0.0);
  const law::Intercept half = law::intercept(land, {0.925, 0.0}, 0.05, 0.05);
  EXPECT_NEAR(half.weight, 0.5, 1e-12);
  EXPECT_NEAR(half.velocity_mps.x(), 0.075 / 0.2, 1e-12);
  land.time_s = 0.01;  // the time to go is floored
  const law::Intercept late = law::intercept(land, {0.7, 0.0}, 0.05, 0.05);
  EXPECT_DOUBLE_EQ(late.weight, 1.0);
  EXPECT_NEAR(late.velocity_mps.x(), 0.3 / 0.05, 1e-12);
}

TEST(PaddleTwist, RegulatedModeMeetsABallFallingFarFromThePaddle) {
  LawParams p;
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  in.ball_position_m = {1.28, 0.0, 1.0};  // 0.4 m off, at rest: the mirror alone moves at 1 m/s
  in.ball_velocity_mps = Vec3::Zero();
  in.ball_velocity_mps.z() = -0.1;
  const PaddleTwist t = paddle_twist(p, in, ball);
  const double time_s = (-0.1 + std::sqrt(0.01 + 2.0 * 9.81 * 0.78)) / 9.81;
  EXPECT_NEAR(t.task[0], 0.4 / time_s, 1e-9);
  EXPECT_NEAR(t.task[1], 0.0, 1e-12);
  p.intercept = false;
  EXPECT_NEAR(paddle_twist(p, in, ball).task[0],
              law::eq1_xy_implicit(5.0, 1.0, {1.28, 0.0}, {0.88, 0.0}, Vec2::Zero()).x(), 1e-12);
  p.intercept = true;
  p.mode = LawMode::kPaper;  // the paper's law stays as written
  EXPECT_NEAR(paddle_twist(p, in, ball).task[0], 5.0 * 0.4, 1e-12);
}

TEST(PaddleTwist, RegulatedModeDescendsOnlyWhileInterceptingTowardTheBase) {
  LawParams p;
  p.paddle_floor_m = -1.0;  // the paddle is 0.08 m above the default floor here: the floor's test
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  in.ball_velocity_mps = {0.0, 0.0, -0.1};
  const double time_s = (-0.1 + std::sqrt(0.01 + 2.0 * 9.81 * 0.58)) / 9.81;
  LawParams flat = p;
  flat.intercept_descent = 0.0;
  in.ball_position_m = {0.48, 0.0, 0.8};  // 0.4 m toward the base
  EXPECT_NEAR(paddle_twist(p, in, ball).task[2] - paddle_twist(flat, in, ball).task[2],
              -0.4 / time_s, 1e-9);
  in.ball_position_m = {1.28, 0.0, 0.8};  // 0.4 m away from it: no descent
  EXPECT_NEAR(paddle_twist(p, in, ball).task[2], paddle_twist(flat, in, ball).task[2], 1e-12);
}

// The iiwa 7's reach at the paper's pose (tests/unit/rt_core/reach_test.cpp computes it from the
// model): centre 1.116 m from the base axis at the paddle's home height 0.194 m, rim 1.291 m.
PaddleReach paper_reach() {
  PaddleReach r;
  r.shoulder_z_m = 0.3405;
  r.arm_m = 0.799;
  r.wrist_out_m = 0.3305;
  r.radius_m = 0.175;
  r.home_z_m = 0.194;
  return r;
}

TEST(Law, ReachAimMeetsABallBeyondTheCentresReachOffCentreInsideIt) {
  EXPECT_EQ(law::reach_aim({1.0, 0.2}, 1.096, 0.1), Vec2(1.0, 0.2));  // inside: the landing
  const Vec2 near = law::reach_aim({1.15, 0.0}, 1.096, 0.1);          // 0.1 m short of it
  EXPECT_NEAR(near.x(), 1.05, 1e-12);
  EXPECT_NEAR(near.y(), 0.0, 1e-12);
  const Vec2 far = law::reach_aim({1.2 * 0.8, 1.2 * 0.6}, 1.096, 0.1);  // pulled in to the reach
  EXPECT_NEAR(far.norm(), 1.096, 1e-12);
  EXPECT_NEAR(far.y() / far.x(), 0.75, 1e-12);  // along the landing's own direction
}

TEST(Law, ReturnTiltTiltsTheNormalTowardTheAxis) {
  // Landing 0.3 m beyond the axis in +x, at 4 m/s in and 3 m/s out: u = 0.3 g / 6 = 0.4905 m/s,
  // tilt atan(u / 7) toward -x (a pitch, no roll).
  const Vec2 t = law::return_tilt({1.18, 0.0}, {0.88, 0.0}, 4.0, 3.0, 9.81);
  EXPECT_NEAR(t.x(), 0.0, 1e-12);
  EXPECT_NEAR(t.y(), -std::atan(0.3 * 9.81 / 6.0 / 7.0), 1e-12);
  const Vec2 side = law::return_tilt({0.88, 0.3}, {0.88, 0.0}, 4.0, 3.0, 9.81);  // a +y landing
  EXPECT_GT(side.x(), 0.0);  // rolled: the normal toward -y
  EXPECT_NEAR(side.y(), 0.0, 1e-12);
}

TEST(Law, ReachGuardNeverCommandsTheCentreOutwardBeyondItsReach) {
  // Well inside: untouched; near the reach: outward speed capped at kReachGain times the room;
  // outside: pulled back in; tangential motion kept.
  EXPECT_EQ(law::reach_guard({0.5, 0.2}, {0.88, 0.0}, 1.096), Vec2(0.5, 0.2));
  const Vec2 near = law::reach_guard({0.5, 0.2}, {1.076, 0.0}, 1.096);
  EXPECT_NEAR(near.x(), law::kReachGain * 0.02, 1e-12);
  EXPECT_NEAR(near.y(), 0.2, 1e-12);
  EXPECT_LT(law::reach_guard({0.5, 0.0}, {1.106, 0.0}, 1.096).x(), 0.0);
  EXPECT_EQ(law::reach_guard({-0.5, 0.0}, {1.106, 0.0}, 1.096), Vec2(-0.5, 0.0));  // inward: kept
}

// A ball falling to 1.2 m from the base axis, between the centre's reach (1.116 m) and the rim's
// (1.291 m): the intercept aims the centre inside its reach, short of the ball, and the tilt
// target sends the ball back toward the axis.
TEST(PaddleTwist, ARimBandLandingIsMetInsideTheReachTiltedBackTowardTheAxis) {
  LawParams p;
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  in.paddle_position_m = {0.88, 0.0, 0.194};
  in.paddle_home_z_m = 0.194;
  in.reach = paper_reach();
  in.ball_position_m = {1.2, 0.0, 1.0};
  in.ball_velocity_mps = {0.0, 0.0, -0.1};
  const PaddleTwist t = paddle_twist(p, in, ball);
  EXPECT_TRUE(t.rim_intercept);
  const double reach_m = in.reach.centre_at(0.194) - p.reach_margin_m;
  EXPECT_NEAR(reach_m, 1.116 - 0.02, 1e-3);
  const double time_s = (-0.1 + std::sqrt(0.01 + 2.0 * 9.81 * (1.0 - 0.214))) / 9.81;
  // The aim: 0.1 m short of the landing at 1.2 m, inside the reach: 1.1 m pulled in to 1.096 m.
  EXPECT_NEAR(t.task[0], (reach_m - 0.88) / time_s, 1e-9);
  EXPECT_LT(0.88 + t.task[0] * time_s, in.reach.centre_at(0.194));
  EXPECT_NEAR(t.task[1], 0.0, 1e-12);
  // Tilted back: the pitch target turns the normal toward the axis (-x), more than the bowl.
  EXPECT_LT(t.theta_des.y(), -0.02);
  EXPECT_NEAR(t.task[4], 5.0 * t.theta_des.y(), 1e-12);  // the paddle face up now
  EXPECT_LT(t.theta_des.y(), law::limit_accel(law::eq3_tilt_target(0.5, {0.32, 0.0}), {0.32, 0.0},
                                              Vec2::Zero(), 0.5, 10.0)
                                 .y());
  // The paddle already at its reach: nothing outward.
  in.paddle_position_m.x() = reach_m;
  EXPECT_LE(paddle_twist(p, in, ball).task[0], 1e-12);
  // Inside the centre's reach the intercept aims at the landing, as before.
  in.paddle_position_m.x() = 0.88;
  in.ball_position_m.x() = 1.05;
  EXPECT_FALSE(paddle_twist(p, in, ball).rim_intercept);
  EXPECT_NEAR(paddle_twist(p, in, ball).task[0], 0.17 / time_s, 1e-9);
  // Not reach-aware: the old intercept, under the ball wherever it lands.
  p.reach_aware = false;
  in.ball_position_m.x() = 1.2;
  EXPECT_FALSE(paddle_twist(p, in, ball).rim_intercept);
  EXPECT_NEAR(paddle_twist(p, in, ball).task[0], 0.32 / time_s, 1e-9);
}

// The intercept's weight, which the executive's saturation step reads: 1 for a ball falling far
// from the paddle, 0 for one falling onto it, rising or in the paper's law.
TEST(PaddleTwist, ThePaddleNeverGoesDownIntoTheFloor) {
  // A far ball toward the base asks for a fast descent (the intercept's); near the floor the
  // downward speed is capped at kReachGain times the height left, and below it the paddle rises.
  LawParams p;
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  in.paddle_home_z_m = 0.35;
  in.reach = paper_reach();
  in.ball_velocity_mps = {0.0, 0.0, -2.0};
  in.ball_position_m = {0.40, 0.0, 0.8};
  in.paddle_position_m = {0.70, 0.0, 0.35};
  const double high = paddle_twist(p, in, ball).task[2];
  EXPECT_LT(high, -0.5);  // the descent, well above the floor
  in.paddle_position_m.z() = p.paddle_floor_m + 0.02;
  EXPECT_NEAR(paddle_twist(p, in, ball).task[2], -law::kReachGain * 0.02, 1e-9);
  in.paddle_position_m.z() = p.paddle_floor_m - 0.01;
  EXPECT_NEAR(paddle_twist(p, in, ball).task[2], law::kReachGain * 0.01, 1e-9);
  p.mode = LawMode::kPaper;  // the paper's law as written: no floor in it
  LawParams no_floor = p;
  no_floor.paddle_floor_m = -10.0;
  EXPECT_EQ(paddle_twist(p, in, ball).task[2], paddle_twist(no_floor, in, ball).task[2]);
}

TEST(PaddleTwist, ReportsTheInterceptsWeight) {
  LawParams p;
  const BallModel ball{9.81, 0.0, 0.85, 0.02};
  LawInput in = centred_input();
  in.paddle_position_m = {0.88, 0.0, 0.35};
  in.paddle_home_z_m = 0.35;
  in.reach = paper_reach();
  in.ball_velocity_mps = {0.0, 0.0, -0.1};
  in.ball_position_m = {0.48, 0.0, 1.0};
  EXPECT_DOUBLE_EQ(paddle_twist(p, in, ball).intercept_weight, 1.0);
  in.ball_position_m = {0.88, 0.0, 1.0};
  EXPECT_DOUBLE_EQ(paddle_twist(p, in, ball).intercept_weight, 0.0);
  in.ball_position_m = {0.48, 0.0, 1.0};
  in.ball_velocity_mps = {0.0, 0.0, 0.5};  // rising: no intercept
  EXPECT_DOUBLE_EQ(paddle_twist(p, in, ball).intercept_weight, 0.0);
  in.ball_velocity_mps = {0.0, 0.0, -0.1};
  p.mode = LawMode::kPaper;
  EXPECT_DOUBLE_EQ(paddle_twist(p, in, ball).intercept_weight, 0.0);
}

// The tilt lever: a tilt that follows the law's command exactly (the ideal IK), stepped every
// dt until the impact. Returns the deviation at the impact; the largest tilt acceleration and the
// largest deviation on the way come back through the pointers.
double lever_flight(double free_rate, double t_go, double accel_max, double dt, double* peak_accel,
                    double* peak_deviation, double deviation = 0.0, double rate = 0.0) {
  *peak_accel = *peak_deviation = 0.0;
  while (t_go > 0.0) {
    const double r = law::tilt_lever_rate(deviation, rate, free_rate, t_go, accel_max, 0.35, dt);
    *peak_accel = std::max(*peak_accel, std::abs(r - rate) / dt);
    const double step = std::min(dt, t_go);  // the impact may fall inside a period
    deviation += r * step;
    rate = r;
    t_go -= step;
    *peak_deviation = std::max(*peak_deviation, std::abs(deviation));
  }
  return deviation;
}

TEST(Law, TiltLeverIsBackOnTargetAtTheImpactWithinTheCap) {
  for (const double free_rate : {-0.8, -0.2, 0.3, 1.0}) {
    for (const double accel_max : {2.0, 5.0, 10.0}) {
      for (const double t_go : {0.05, 0.3, 0.62}) {
        double peak_accel = 0.0, peak_deviation = 0.0;
        const double end =
            lever_flight(free_rate, t_go, accel_max, 0.001, &peak_accel, &peak_deviation);
        EXPECT_NEAR(end, 0.0, 1e-4) << free_rate << " " << accel_max << " " << t_go;
        EXPECT_LE(peak_accel, accel_max * (1.0 + 1e-9)) << free_rate << " " << accel_max;
        // The tilt did leave its target: the lever was used, within the deviation bound.
        if (t_go > 0.1) {
          EXPECT_GT(peak_deviation, 0.005) << free_rate << " " << accel_max;
        }
        EXPECT_LE(peak_deviation, 0.35 + 1e-12);
      }
    }
  }
  // A longer period (the 5 ms of a slow arm) lands on target too.
  double peak_accel = 0.0, peak_deviation = 0.0;
  EXPECT_NEAR(lever_flight(0.5, 0.6, 5.0, 0.005, &peak_accel, &peak_deviation), 0.0, 1e-3);
  EXPECT_LE(peak_accel, 5.0 * (1.0 + 1e-9));
}

TEST(Law, TiltLeverKeepsTheCapFromADeviationOutOfReach) {
  // 0.2 rad off with 50 ms to go needs 160 rad/s^2: the cap holds, the return is as fast as it
  // allows (toward the target, never away).
  double peak_accel = 0.0, peak_deviation = 0.0;
  const double end = lever_flight(0.0, 0.05, 5.0, 0.001, &peak_accel, &peak_deviation, 0.2);
  EXPECT_LE(peak_accel, 5.0 * (1.0 + 1e-9));
  EXPECT_NEAR(end, 0.2 - 0.5 * 5.0 * 0.05 * 0.05, 2e-4);  // less a discrete step
  // With time enough the same deviation is cancelled exactly.
  EXPECT_NEAR(lever_flight(0.0, 0.5, 5.0, 0.001, &peak_accel, &peak_deviation, 0.2), 0.0, 1e-4);
  EXPECT_LE(peak_accel, 5.0 * (1.0 + 1e-9));
  // No impact coming: the free rate, inside the acceleration window.
  EXPECT_DOUBLE_EQ(law::tilt_lever_rate(0.1, 0.0, 1.0, 0.0, 5.0, 0.35, 0.001), 0.005);
}

TEST(PaddleTwist, TheTiltLeverOffsetsTheTiltReferenceAlongTheStroke) {
  LawParams p;  // regulated
  const BallModel ball{9.81, 0.0, 0.6, 0.02};
  LawInput in = centred_input();
  in.period_s = 0.001;
  const PaddleTwist held = paddle_twist(p, in, ball);
  p.tilt_lever = true;
  p.tilt_lever_accel_max_rad_s2 = 5.0;
  p.tilt_lever_rate_per_mps = {-0.5, 0.25};
  // From rest on the target: the offset starts toward the stroke's tilt within the cap, and the
  // law follows the offset reference (K_theta on it) and its rate.
  const PaddleTwist start = paddle_twist(p, in, ball);
  EXPECT_EQ(start.task.head<3>(), held.task.head<3>());
  const double vz = held.task[2];
  ASSERT_GT(vz, 0.1);
  EXPECT_NEAR(start.tilt_lever.rate_rad_s.x(), -0.005, 1e-12);  // 5 rad/s^2 for 1 ms
  EXPECT_NEAR(start.tilt_lever.rate_rad_s.y(), 0.005, 1e-12);
  EXPECT_TRUE(start.tilt_lever.offset_rad.isApprox(start.tilt_lever.rate_rad_s * 0.001, 1e-12));
  EXPECT_NEAR(start.task[3], 5.0 * start.tilt_lever.offset_rad.x() - 0.005, 1e-12);
  // Already on the stroke's tilt rate with time to go: it stays free.
  in.tilt_lever.rate_rad_s = Vec2(-0.5, 0.25) * vz;
  const PaddleTwist free = paddle_twist(p, in, ball);
  EXPECT_NEAR(free.tilt_lever.rate_rad_s.x(), -0.5 * vz, 1e-12);
  EXPECT_NEAR(free.tilt_lever.rate_rad_s.y(), 0.25 * vz, 1e-12);
  // The ball rising: nothing free, the offset brakes toward the target.
  in.ball_velocity_mps.z() = 2.0;
  const PaddleTwist rising = paddle_twist(p, in, ball);
  EXPECT_NEAR(rising.tilt_lever.rate_rad_s.x(), -0.5 * vz + 0.005, 1e-12);
  // Paper mode or no period: the tilts held as before, no plan.
  for (const auto& change : {+[](LawParams&q, LawInput&) { q.mode = LawMode::kPaper; },
                             +[](LawParams&, LawInput&i) { i.period_s = 0.0; }}) {
    LawParams q = p;
    LawInput i = centred_input();
    i.period_s = 0.001;
    change(q, i);
    LawParams q_off = q;
    q_off.tilt_lever = false;
    const PaddleTwist t = paddle_twist(q, i, ball);
    EXPECT_EQ(t.task, paddle_twist(q_off, i, ball).task);
    EXPECT_TRUE(t.tilt_lever.offset_rad.isZero());
  }
}

}  // namespace
}  // namespace juggler::core
