// The plant in both engines (Simbody, MuJoCo): restitution, drag, the joint servo, armature,
// determinism and step time. Each test runs against each engine with the same bounds unless it
// says why not; then what only one engine has (Simbody's two integrators; MuJoCo's warnings, its
// allocation-free step, its model check).
#include "juggler/sim/plant.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <limits>
#include <string>
#include <vector>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/kinematics.hpp"
#include "juggler/sim/contact.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::sim {
namespace {

constexpr double kG = 9.81;
constexpr double kPi = 3.14159265358979323846;
constexpr double kPeriod = 0.001;

const core::RobotModel& iiwa7() {
  static const core::RobotModel m = testing::shipped_model("iiwa7");
  return m;
}

Eigen::Vector3d paddle_centre_at_home() {
  core::PaddleKinematics k;
  core::Kinematics(iiwa7()).paddle(iiwa7().q_home_rad, k);
  return k.W_T_paddle.translation();
}

/// One period, which must succeed.
void step(Plant& plant) {
  ASSERT_TRUE(plant.step()) << "plant fault " << to_string(plant.fault()) << ": "
                            << plant.fault_detail();
}

/// An engine and, for Simbody, its integrator: the variants the tests run against.
struct Variant {
  Engine engine;
  PlantParams::Integrator integrator;
};

Scenario scenario_for(const Variant& v) {
  Scenario sc;
  sc.engine = v.engine;
  sc.plant.integrator = v.integrator;
  return sc;
}

const char* name(const Variant& v) {
  if (v.engine == Engine::kMujoco) return "mujoco";
  return v.integrator == PlantParams::Integrator::kRungeKutta3 ? "simbody_rk3" : "simbody_rk2";
}

constexpr Variant kSimbodyRk3{Engine::kSimbody, PlantParams::Integrator::kRungeKutta3};
constexpr Variant kSimbodyRk2{Engine::kSimbody, PlantParams::Integrator::kRungeKutta2};
constexpr Variant kMujoco{Engine::kMujoco, PlantParams::Integrator::kRungeKutta2};

/// The tests below run once per engine (Simbody with its default integrator, RK2).
class EnginePlant : public ::testing::TestWithParam<Variant> {
 protected:
  [[nodiscard]] Scenario scenario() const { return scenario_for(GetParam()); }
  [[nodiscard]] bool mujoco() const { return GetParam().engine == Engine::kMujoco; }
};

struct Bounce {
  double v_in = 0.0;    // ball speed at first touch (world frame)
  double v_out = 0.0;   // ball speed at release (world frame)
  double rel_in = 0.0;  // normal speed relative to the paddle, as the plant measured it
  double rel_out = 0.0;
  double paddle_recoil_mps = 0.0;  // largest paddle speed after the hit
  double max_penetration_m = 0.0;
  double min_centre_height_m = 1e9;  // lowest ball centre above the paddle centre
  std::uint64_t hits_after_rebound = 0;
};

/// Drops the ball (no drag) onto the paddle held at home so that it arrives at `v_impact`;
/// runs until it is back on its way up and clear.
Bounce drop(Scenario sc, double restitution, double v_impact) {
  sc.ball.drag_coefficient = 0.0;
  sc.ball.restitution = restitution;
  const Eigen::Vector3d c = paddle_centre_at_home();
  const double touch_z = c.z() + 0.5 * iiwa7().paddle.thickness_m + sc.ball.radius_m;
  sc.ball.start_position_m =
      Eigen::Vector3d(c.x() + 0.01, c.y() - 0.02, touch_z + v_impact * v_impact / (2 * kG));
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  Bounce b;
  double gap_pre = 0.0, vz_pre = 0.0;
  for (int k = 0; k < 3000; ++k) {
    step(plant);
    const Truth& t = plant.truth();
    b.max_penetration_m = std::max(b.max_penetration_m, t.penetration_m);
    b.min_centre_height_m = std::min(b.min_centre_height_m, t.ball_position_m.z() - c.z());
    b.paddle_recoil_mps = std::max(b.paddle_recoil_mps, t.paddle_velocity_mps.norm());
    if (t.hits == 0) {
      gap_pre = -t.penetration_m;
      vz_pre = t.ball_velocity_mps.z();
    } else if (!t.in_contact) {
      // Energy (no drag) carries the speeds from the sampled steps to the touch height.
      b.v_in = std::sqrt(vz_pre * vz_pre + 2 * kG * gap_pre);
      const double vz = t.ball_velocity_mps.z();
      b.v_out = std::sqrt(vz * vz + 2 * kG * (-t.penetration_m));
      EXPECT_GT(vz, 0.0);
      b.rel_in = t.impact_speed_mps;
      b.rel_out = t.rebound_speed_mps;
      b.hits_after_rebound = t.hits;
      break;
    }
  }
  return b;
}

// The drop-test table of docs/mujoco.md: e 0.6, 0.7, 0.85, 0.92 at 2, 3 and 4.5 m/s.
TEST_P(EnginePlant, RestitutionMatchesConfigAcrossImpactSpeeds) {
  for (double e : {0.6, 0.7, 0.85, 0.92}) {
    for (double v : {2.0, 3.0, 4.5}) {
      const Bounce b = drop(scenario(), e, v);
      const double relative = b.rel_out / b.rel_in;
      const double world = b.v_out / b.v_in;
      std::printf(
          "[ restitution %s ] e %.2f impact %.3f m/s: relative %.4f (%.3f -> %.3f m/s), "
          "ball only %.4f, paddle recoil %.3f m/s, max penetration %.2f mm\n",
          name(GetParam()), e, b.v_in, relative, b.rel_in, b.rel_out, world, b.paddle_recoil_mps,
          b.max_penetration_m * 1e3);
      EXPECT_NEAR(b.v_in, v, 0.01);
      // The configured restitution is that of the contact: relative to the paddle, which
      // recoils (the wrist is light), so the ball alone comes back a little slower.
      EXPECT_NEAR(relative, e, 0.03) << "e " << e << " v " << v;
      EXPECT_LT(world, relative);
      EXPECT_NEAR(world, e, 0.06) << "e " << e << " v " << v;
      EXPECT_EQ(b.hits_after_rebound, 1u);
      // Never through: the centre stays above the face, the overlap stays small.
      EXPECT_GT(b.min_centre_height_m, 0.5 * iiwa7().paddle.thickness_m);
      EXPECT_LT(b.max_penetration_m, 0.003);
    }
  }
}

TEST_P(EnginePlant, EveryBounceCountsOnce) {
  Scenario sc = scenario();
  sc.ball.drag_coefficient = 0.0;
  const Eigen::Vector3d c = paddle_centre_at_home();
  sc.ball.start_position_m = c + Eigen::Vector3d(0.0, 0.0, 0.5);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  int rebounds = 0;  // downward-to-upward velocity reversals
  double vz_prev = 0.0;
  for (int k = 0; k < 4000 && rebounds < 5; ++k) {
    step(plant);
    const double vz = plant.truth().ball_velocity_mps.z();
    if (vz_prev < 0.0 && vz > 0.0 && !plant.truth().in_contact) ++rebounds;
    if (!plant.truth().in_contact) vz_prev = vz;
    ASSERT_GT(plant.truth().ball_position_m.z(), c.z());
  }
  EXPECT_EQ(rebounds, 5);
  EXPECT_EQ(plant.truth().hits, 5u);
  // MuJoCo steps finely only near the paddle, and never meets the ball on a coarse step.
  EXPECT_EQ(plant.stats().coarse_contact_ticks, 0u);
  if (mujoco()) {
    EXPECT_GT(plant.stats().contact_ticks, 5u);
  }
}

TEST_P(EnginePlant, ResetBallServesANewBallNow) {
  Scenario sc = scenario();
  sc.ball.drag_coefficient = 0.0;
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  for (int n = 0; n < 100; ++n) step(plant);
  const Eigen::Vector3d p(0.9, 0.1, 1.5), v(0.0, 0.5, 1.0);
  plant.reset_ball(p, v);
  EXPECT_EQ(plant.truth().ball_position_m, p);
  EXPECT_EQ(plant.truth().ball_velocity_mps, v);
  step(plant);
  EXPECT_EQ(plant.time_ns(), 101'000'000);
  // Simbody integrates a free flight exactly; MuJoCo's semi-implicit Euler moves the ball by
  // h (v - g h), half a g h^2 short of the parabola.
  const double exact = p.z() + v.z() * kPeriod - 0.5 * kG * kPeriod * kPeriod;
  const double euler = p.z() + kPeriod * (v.z() - kG * kPeriod);
  EXPECT_NEAR(plant.truth().ball_position_m.z(), mujoco() ? euler : exact, 1e-12);
}

// The world has a floor (issue 15, item 3): a dropped ball comes to rest on it where it fell,
// instead of falling on through the world (a second run against one emulator found it at -9.3 m).
TEST_P(EnginePlant, ADroppedBallComesToRestOnTheFloor) {
  for (const double floor_z : {-1.0, -0.2}) {
    SCOPED_TRACE(floor_z);
    Scenario sc = scenario();
    sc.plant.floor_z_m = floor_z;
    sc.ball.start_position_m = Eigen::Vector3d(1.3, -0.6, 0.4);  // beside the arm
    sc.ball.start_velocity_mps = Eigen::Vector3d(0.0, 0.0, 1.0);
    Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
    for (int n = 0; n < 1500; ++n) step(plant);
    const Truth& t = plant.truth();
    EXPECT_DOUBLE_EQ(t.ball_position_m.z(), floor_z + sc.ball.radius_m);
    EXPECT_EQ(t.ball_velocity_mps, Eigen::Vector3d::Zero());
    EXPECT_NEAR(t.ball_position_m.x(), 1.3, 1e-9);
    EXPECT_NEAR(t.ball_position_m.y(), -0.6, 1e-9);
    EXPECT_EQ(t.hits, 0u);
  }
  Scenario below = scenario();
  below.plant.floor_z_m = 2.0;  // above the ball's start
  EXPECT_THROW(Plant(iiwa7(), below, kPeriod, iiwa7().q_home_rad), std::invalid_argument);
}

TEST_P(EnginePlant, FreeFallMatchesAnalyticQuadraticDrag) {
  Scenario sc = scenario();
  sc.ball.drag_coefficient = 0.47;
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);  // far from the arm
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  const double k = drag_per_m(sc.ball);
  const double vt = std::sqrt(kG / k);  // terminal speed
  double worst_z = 0.0, worst_v = 0.0, worst_z_bound = 0.0;
  for (int n = 1; n <= 2000; ++n) {
    step(plant);
    const double t = n * kPeriod;
    const double v = -vt * std::tanh(kG * t / vt);
    const double z = 30.0 - vt * vt / kG * std::log(std::cosh(kG * t / vt));
    worst_z = std::max(worst_z, std::abs(plant.truth().ball_position_m.z() - z));
    worst_v = std::max(worst_v, std::abs(plant.truth().ball_velocity_mps.z() - v));
    // First-order Euler (MuJoCo at its 1 ms step): the position trails by at most g h t / 2.
    worst_z_bound = std::max(worst_z_bound, 0.5 * kG * kPeriod * t);
  }
  std::printf(
      "[ drag %s ] vt %.3f m/s; after 2 s v %.4f m/s (vacuum %.4f); worst |dz| %.2e m, "
      "|dv| %.2e m/s\n",
      name(GetParam()), vt, plant.truth().ball_velocity_mps.z(), -kG * 2.0, worst_z, worst_v);
  if (mujoco()) {
    EXPECT_LT(worst_z, worst_z_bound);
    // Euler's velocity error is at most h / 2 times the acceleration's whole change (< g).
    EXPECT_LT(worst_v, 0.5 * kPeriod * kG);
  } else {
    EXPECT_LT(worst_z, 1e-5);
    EXPECT_LT(worst_v, 1e-5);
  }
  EXPECT_NEAR(plant.truth().ball_position_m.x(), -1.0, 1e-12);
}

TEST_P(EnginePlant, HoldsHomeAgainstGravity) {
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);  // out of the way
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  double drift = 0.0;
  for (int n = 0; n < 2000; ++n) {
    plant.set_command(iiwa7().q_home_rad);
    step(plant);
    drift = std::max(drift, (plant.q() - iiwa7().q_home_rad).cwiseAbs().maxCoeff());
  }
  std::printf("[ servo hold %s ] max drift over 2 s %.2e rad; tau A2 %.2f N m, A4 %.2f N m\n",
              name(GetParam()), drift, plant.tau()[1], plant.tau()[3]);
  EXPECT_LT(drift, 1e-3);
  EXPECT_GT(std::abs(plant.tau()[1]), 1.0);  // it really is holding the arm up
}

TEST_P(EnginePlant, HoldsHomeThroughBallImpacts) {
  Scenario sc = scenario();
  sc.ball.start_position_m = paddle_centre_at_home() + Eigen::Vector3d(0.03, 0.05, 1.0);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  double drift = 0.0;
  int worst_joint = 0;
  for (int n = 0; n < 3000; ++n) {
    step(plant);
    int j = 0;
    const double d = (plant.q() - iiwa7().q_home_rad).cwiseAbs().maxCoeff(&j);
    if (d > drift) {
      drift = d;
      worst_joint = j;
    }
  }
  std::printf(
      "[ servo hold %s ] max deviation over 3 s with %llu impacts from 1 m: %.2e rad (A%d)\n",
      name(GetParam()), static_cast<unsigned long long>(plant.truth().hits), drift,
      worst_joint + 1);
  EXPECT_GE(plant.truth().hits, 3u);
  // An off-centre hit spins the light wrist a little (its armature, 0.1 kg m^2, limits it).
  EXPECT_LT(drift, 3e-3);
}

// Peak joint speed (rad/s) of an arm holding home while a 145 g ball drops 0.5 m onto the
// paddle's rim.
double peak_speed_after_a_heavy_impact(const core::RobotModel& model, Scenario sc) {
  sc.ball.mass_kg = 0.145;
  sc.ball.radius_m = 0.032;
  sc.ball.start_position_m = paddle_centre_at_home() + Eigen::Vector3d(0.1, 0.05, 0.5);
  Plant plant(model, sc, kPeriod, model.q_home_rad);
  double peak = 0.0;
  for (int n = 0; n < 600; ++n) {
    step(plant);
    peak = std::max(peak, plant.qdot().cwiseAbs().maxCoeff());
  }
  EXPECT_GE(plant.truth().hits, 1u);
  return peak;
}

TEST_P(EnginePlant, ArmatureFromTheModelFileStiffensTheArmAgainstImpacts) {
  core::RobotModel bare = iiwa7();
  for (core::Joint& j : bare.joints) {
    EXPECT_GT(j.armature_kgm2, 0.0);  // the shipped model carries it
    j.armature_kgm2 = 0.0;
  }
  const double with = peak_speed_after_a_heavy_impact(iiwa7(), scenario());
  const double without = peak_speed_after_a_heavy_impact(bare, scenario());
  std::printf(
      "[ armature %s ] peak joint speed after a 145 g impact: %.3f rad/s with, %.3f without\n",
      name(GetParam()), with, without);
  EXPECT_LT(with, 0.5 * without);
}

// The armature is the arm's mass-matrix diagonal: where the servo gets the torque its law asks
// for (computed torque, the armature known), the arm follows the same path with and without it.
TEST_P(EnginePlant, ArmatureLeavesAnUnsaturatedServoPathUnchanged) {
  core::RobotModel bare = iiwa7();
  for (core::Joint& j : bare.joints) j.armature_kgm2 = 0.0;
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);  // out of the way
  Plant with(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  Plant without(bare, sc, kPeriod, bare.q_home_rad);
  double worst = 0.0;
  double tau_gap = 0.0;
  for (int n = 1; n <= 1000; ++n) {  // a 1 s swing of every joint from rest, 0.2 rad at 1 Hz
    const double phase = 2.0 * kPi * n * kPeriod;
    const core::Vec7 q = iiwa7().q_home_rad + core::Vec7::Constant(0.1 * (1.0 - std::cos(phase)));
    with.set_command(q);
    without.set_command(q);
    step(with);
    step(without);
    worst = std::max(worst, (with.q() - without.q()).cwiseAbs().maxCoeff());
    tau_gap = std::max(tau_gap, (with.tau() - without.tau()).cwiseAbs().maxCoeff());
  }
  std::printf("[ armature %s ] unsaturated swing: path gap %.2e rad, drive torque gap %.2f N m\n",
              name(GetParam()), worst, tau_gap);
  EXPECT_LT(worst, 1e-6);
  EXPECT_GT(tau_gap, 0.1);  // the drives do spend the rotors' torque
}

// A drive at its torque limit accelerates the joint plus its rotor: with the wrist's armature
// (0.1 kg m^2 against a link inertia about A7 of about 0.01) a saturating step on A7 gets the
// joint far less speed than on the bare arm, the drive torque at the limit in both.
TEST_P(EnginePlant, ASaturatedDriveAcceleratesItsRotorToo) {
  core::RobotModel bare = iiwa7();
  for (core::Joint& j : bare.joints) j.armature_kgm2 = 0.0;
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);
  const auto speed_after_step = [&](const core::RobotModel& model, double& tau_a7) {
    Plant plant(model, sc, kPeriod, model.q_home_rad);
    core::Vec7 q = model.q_home_rad;
    q[6] += 0.5;  // the servo asks for ~18,000 rad/s^2: beyond any drive
    for (int n = 0; n < 5; ++n) {
      plant.set_command(q);
      step(plant);
    }
    tau_a7 = plant.tau()[6];
    return plant.qdot()[6];
  };
  double tau_with = 0.0;
  double tau_without = 0.0;
  const double with = speed_after_step(iiwa7(), tau_with);
  const double without = speed_after_step(bare, tau_without);
  std::printf(
      "[ armature %s ] A7 speed 5 ms into a saturating step: %.3f rad/s with, %.3f without "
      "(drive torque %.1f / %.1f N m)\n",
      name(GetParam()), with, without, tau_with, tau_without);
  EXPECT_NEAR(std::abs(tau_with), iiwa7().joints[6].tau_max_Nm, 1e-9);
  EXPECT_GT(with, 0.0);
  EXPECT_LT(with, 0.3 * without);
}

TEST_P(EnginePlant, RejectsABadPeriodOrModel) {
  EXPECT_THROW(Plant(iiwa7(), scenario(), 0.0, iiwa7().q_home_rad), std::invalid_argument);
  core::RobotModel m = iiwa7();
  m.joints[3].link.mass_kg = 0.0;
  EXPECT_THROW(Plant(m, scenario(), kPeriod, m.q_home_rad), std::invalid_argument);
}

void expect_within_torque_limits(const Plant& plant) {
  for (int i = 0; i < core::kJoints; ++i) {
    ASSERT_LE(std::abs(plant.tau()[i]),
              iiwa7().joints[static_cast<std::size_t>(i)].tau_max_Nm + 1e-9)
        << "joint " << i;
  }
}

TEST_P(EnginePlant, ServoSettlesAfterAStepWithinTorqueLimits) {
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  core::Vec7 target = iiwa7().q_home_rad;
  target += core::Vec7::Constant(0.1);
  bool saturated = false;
  for (int n = 0; n < 500; ++n) {
    plant.set_command(target);
    step(plant);
    expect_within_torque_limits(plant);
    for (int i = 0; i < core::kJoints; ++i) {
      saturated |=
          std::abs(plant.tau()[i]) >= iiwa7().joints[static_cast<std::size_t>(i)].tau_max_Nm - 1e-9;
    }
  }
  const double err = (plant.q() - target).cwiseAbs().maxCoeff();
  std::printf(
      "[ servo step %s ] 0.1 rad on every joint: error after 0.5 s %.2e rad (saturated: %s)\n",
      name(GetParam()), err, saturated ? "yes" : "no");
  EXPECT_TRUE(saturated);  // a step is a torque-limited move, as on the real arm
  EXPECT_LT(err, 1e-4);
}

TEST_P(EnginePlant, ServoTracksJugglingSpeedMotionTightly) {
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  // Every joint at once: 0.25 rad amplitude at 1.5 Hz, i.e. up to 1.2 rad/s and 11 rad/s^2 (the
  // acceleration limits of A1-A3 are 8.6-8.7; this is a hard test).
  const double A = 0.25, w = 2 * kPi * 1.5;
  // The command sent for time t is the position to reach at t, one period after it was sent.
  double worst = 0.0;
  for (int n = 1; n <= 2000; ++n) {
    const double t = n * kPeriod;
    const core::Vec7 cmd = iiwa7().q_home_rad + core::Vec7::Constant(A * (1 - std::cos(w * t)));
    plant.set_command(cmd);
    step(plant);
    expect_within_torque_limits(plant);
    worst = std::max(worst, (plant.q() - cmd).cwiseAbs().maxCoeff());
  }
  std::printf("[ servo track %s ] max |q(t) - q_cmd(t)| %.2e rad\n", name(GetParam()), worst);
  EXPECT_LT(worst, 1e-3);
}

TEST_P(EnginePlant, LongerPeriodsKeepAOneKilohertzServo) {
  // FRI also runs at 2, 5 and 10 ms: the servo still updates every 1 ms, along the line
  // between commands.
  Scenario sc = scenario();
  sc.ball.start_position_m = Eigen::Vector3d(-1.0, -1.0, 30.0);
  constexpr double kLong = 0.005;
  Plant plant(iiwa7(), sc, kLong, iiwa7().q_home_rad);
  EXPECT_EQ(plant.period_ns(), 5'000'000);
  double worst = 0.0;
  for (int n = 1; n <= 400; ++n) {
    const double t = n * kLong;
    const core::Vec7 cmd =
        iiwa7().q_home_rad + core::Vec7::Constant(0.25 * (1 - std::cos(2 * kPi * t)));
    plant.set_command(cmd);
    step(plant);
    EXPECT_EQ(plant.time_ns(), n * 5'000'000);
    worst = std::max(worst, (plant.q() - cmd).cwiseAbs().maxCoeff());
  }
  std::printf("[ servo track 5 ms %s ] max |q(t) - q_cmd(t)| %.2e rad\n", name(GetParam()), worst);
  EXPECT_LT(worst, 2e-3);
}

/// A busy run: the arm moving, the ball bouncing on the paddle.
struct BusyRun {
  std::vector<double> trace;
  double us_per_step = 0.0;      // wall
  double cpu_us_per_step = 0.0;  // this thread's CPU time
  PlantStats stats;
  std::uint64_t hits = 0;
  std::uint64_t allocations = 0;  // counted by the malloc guard over the steps
};

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

BusyRun busy_run(int steps, const Variant& variant) {
  Scenario sc = scenario_for(variant);
  sc.ball.drag_coefficient = 0.47;
  sc.ball.restitution = 0.95;  // keeps it bouncing about twice a second, as when juggling
  sc.ball.start_position_m = paddle_centre_at_home() + Eigen::Vector3d(0.0, 0.0, 0.45);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  BusyRun run;
  run.trace.reserve(static_cast<std::size_t>(steps) * 10);
  const double c0 = thread_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t allocations_before = core::alloc::count();
  for (int n = 1; n <= steps; ++n) {
    const double t = n * kPeriod;
    // The paddle swings a few cm sideways under the (frictionless) ball, level, and the wrist
    // rolls a little.
    core::Vec7 cmd = iiwa7().q_home_rad;
    cmd[0] += 0.05 * std::sin(2 * kPi * 0.7 * t);
    cmd[6] += 0.02 * std::sin(2 * kPi * 1.3 * t);
    plant.set_command(cmd);
    {
      const core::alloc::Scope counting;
      if (!plant.step()) break;
    }
    for (int i = 0; i < core::kJoints; ++i) run.trace.push_back(plant.q()[i]);
    for (int i = 0; i < 3; ++i) run.trace.push_back(plant.truth().ball_position_m[i]);
  }
  run.allocations = core::alloc::count() - allocations_before;
  const auto t1 = std::chrono::steady_clock::now();
  run.us_per_step = std::chrono::duration<double, std::micro>(t1 - t0).count() / steps;
  run.cpu_us_per_step = (thread_cpu_s() - c0) * 1e6 / steps;
  run.stats = plant.stats();
  run.hits = plant.truth().hits;
  EXPECT_EQ(plant.fault(), PlantFault::kNone) << plant.fault_detail();
  return run;
}

TEST_P(EnginePlant, SameInputsGiveABitIdenticalTrajectory) {
  const BusyRun a = busy_run(1500, GetParam());
  const BusyRun b = busy_run(1500, GetParam());
  EXPECT_GE(a.hits, 1u);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  EXPECT_TRUE(a.trace == b.trace);
}

TEST_P(EnginePlant, StepTimeIsReported) {
  const BusyRun r = busy_run(3000, GetParam());
  std::printf(
      "[ step time %s ] %.1f us CPU (%.1f us wall) per 1 ms step over 3 s with motion and "
      "%llu bounces; %.2f internal steps (%.2f attempted, %.2f evaluations) per period; "
      "%llu allocations\n",
      name(GetParam()), r.cpu_us_per_step, r.us_per_step, static_cast<unsigned long long>(r.hits),
      static_cast<double>(r.stats.internal_steps) / static_cast<double>(r.stats.steps),
      static_cast<double>(r.stats.attempted_steps) / static_cast<double>(r.stats.steps),
      static_cast<double>(r.stats.realizations) / static_cast<double>(r.stats.steps),
      static_cast<unsigned long long>(r.allocations));
  EXPECT_GE(r.hits, 5u);
  EXPECT_GT(r.cpu_us_per_step,
            0.0);  // measured and reported; speed is bench/'s business, not a test's
}

INSTANTIATE_TEST_SUITE_P(Engines, EnginePlant, ::testing::Values(kSimbodyRk2, kMujoco),
                         [](const ::testing::TestParamInfo<Variant>& p) {
                           return std::string(name(p.param));
                         });

// Simbody's other integrator (RK3) gives the same contact, at about a third more time per step.
TEST(SimbodyPlant, Rk3RestitutionMatchesConfigAcrossImpactSpeeds) {
  for (double e : {0.85, 0.6}) {
    for (double v : {2.0, 3.0, 4.5}) {
      const Bounce b = drop(scenario_for(kSimbodyRk3), e, v);
      std::printf("[ restitution simbody_rk3 ] e %.2f impact %.3f m/s: relative %.4f\n", e, b.v_in,
                  b.rel_out / b.rel_in);
      EXPECT_NEAR(b.rel_out / b.rel_in, e, 0.03) << "e " << e << " v " << v;
      EXPECT_EQ(b.hits_after_rebound, 1u);
    }
  }
  const BusyRun r = busy_run(3000, kSimbodyRk3);
  std::printf("[ step time simbody_rk3 ] %.1f us CPU per 1 ms step; %.2f evaluations per period\n",
              r.cpu_us_per_step,
              static_cast<double>(r.stats.realizations) / static_cast<double>(r.stats.steps));
  EXPECT_GE(r.hits, 5u);
}

// Simbody allocates inside its integrator (so its steps are counted apart in the closed loop);
// MuJoCo's step allocates nothing, bounces included.
TEST(MujocoPlant, StepsAllocateNothingAndSimbodysDo) {
  ASSERT_TRUE(core::alloc::hooked() && core::alloc::self_test());  // the 0 below is not vacuous
  const BusyRun mujoco = busy_run(2000, kMujoco);
  const BusyRun simbody = busy_run(200, kSimbodyRk2);
  EXPECT_GE(mujoco.hits, 3u);
  EXPECT_EQ(mujoco.allocations, 0u);
  EXPECT_GT(simbody.allocations, 100u);
  Plant m(iiwa7(), scenario_for(kMujoco), kPeriod, iiwa7().q_home_rad);
  Plant s(iiwa7(), scenario_for(kSimbodyRk2), kPeriod, iiwa7().q_home_rad);
  EXPECT_FALSE(m.allocates_in_step());
  EXPECT_TRUE(s.allocates_in_step());
}

// MuJoCo resets its data on a bad number and carries on with only a warning; the plant turns the
// warning into a named fault, keeps its last good outputs and steps no more. (The HAL arm
// refuses a non-finite command; the plant itself takes what it is given.)
TEST(MujocoPlant, AWarningEndsThePlantWithANamedFault) {
  Scenario sc = scenario_for(kMujoco);
  sc.ball.start_position_m = paddle_centre_at_home() + Eigen::Vector3d(0.0, 0.0, 0.3);
  Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  core::Vec7 q = iiwa7().q_home_rad;
  for (int n = 0; n < 50; ++n) {
    q[0] += 1e-4;
    plant.set_command(q);
    step(plant);
  }
  const core::Vec7 q_before = plant.q();
  q[3] = std::numeric_limits<double>::quiet_NaN();
  plant.set_command(q);
  EXPECT_FALSE(plant.step());
  EXPECT_EQ(plant.fault(), PlantFault::kBadAcceleration);
  EXPECT_STREQ(to_string(plant.fault()), "bad_acceleration");
  EXPECT_NE(std::string(plant.fault_detail()).find("reset its data"), std::string::npos);
  EXPECT_EQ(plant.fault_time_ns(), 51'000'000);
  EXPECT_EQ(plant.time_ns(), 50'000'000);  // the failed step did not count
  EXPECT_EQ(plant.q(), q_before);          // not MuJoCo's reset pose (all zeros)
  EXPECT_TRUE(plant.q().allFinite());
  EXPECT_FALSE(plant.step());  // latched
  EXPECT_EQ(plant.time_ns(), 50'000'000);
}

// The same bad input in Simbody: its state turns non-finite, also a named fault.
TEST(SimbodyPlant, ANonFiniteStateEndsThePlantWithANamedFault) {
  Plant plant(iiwa7(), scenario_for(kSimbodyRk2), kPeriod, iiwa7().q_home_rad);
  step(plant);
  core::Vec7 q = iiwa7().q_home_rad;
  q[3] = std::numeric_limits<double>::quiet_NaN();
  plant.set_command(q);
  EXPECT_FALSE(plant.step());
  std::printf("[ simbody NaN ] fault %s: %s\n", to_string(plant.fault()), plant.fault_detail());
  EXPECT_TRUE(plant.fault() == PlantFault::kNonFiniteState ||
              plant.fault() == PlantFault::kEngineError);
  EXPECT_FALSE(plant.step());
  EXPECT_TRUE(plant.q().allFinite());
}

TEST(Plant, RefusesANonFiniteBall) {
  for (const Variant& v : {kSimbodyRk2, kMujoco}) {
    Plant plant(iiwa7(), scenario_for(v), kPeriod, iiwa7().q_home_rad);
    EXPECT_THROW(
        plant.reset_ball(Eigen::Vector3d(0.9, 0.0, 1.0),
                         Eigen::Vector3d(0.0, 0.0, std::numeric_limits<double>::quiet_NaN())),
        std::invalid_argument);
    step(plant);
  }
}

// An inertia MuJoCo will not take (it breaks the triangle inequality) is reported with the key
// that made it.
TEST(MujocoPlant, AModelMujocoRejectsNamesTheKey) {
  core::RobotModel m = iiwa7();
  m.joints[3].link.principal_inertia_kgm2 = Eigen::Vector3d(0.001, 0.001, 0.5);
  try {
    Plant plant(m, scenario_for(kMujoco), kPeriod, m.q_home_rad);
    FAIL() << "MuJoCo accepted an inertia that breaks the triangle inequality";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    std::printf("[ rejected ] %s\n", what.c_str());
    EXPECT_NE(what.find("robot.model (joint A4 and its link)"), std::string::npos) << what;
    EXPECT_NE(what.find("MuJoCo rejects"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line";
  }
}

TEST(MujocoPlant, ContactParametersComeFromTheRestitution) {
  Scenario sc = scenario_for(kMujoco);
  sc.ball.restitution = 0.85;
  const Plant plant(iiwa7(), sc, kPeriod, iiwa7().q_home_rad);
  const ContactParams c = plant.contact_params();
  const double k = sc.plant.contact_stiffness_npm / sc.ball.mass_kg;
  EXPECT_DOUBLE_EQ(c.solref[0], -k);
  EXPECT_NEAR(c.solref[1], -2.0 * c.damping_ratio * std::sqrt(k), 1e-9);
  EXPECT_NEAR(c.damping_ratio, damping_ratio_for_restitution(0.85), 1e-15);
  EXPECT_DOUBLE_EQ(c.solimp[0], 0.9999);
  // The contact's half-period, about 0.52 ms for the 2.7 g ball, in at least 10 steps.
  EXPECT_LE(c.contact_step_s, kPi / std::sqrt(k) / sc.plant.contact_steps + 1e-12);
  EXPECT_GT(c.contact_step_s, 0.0);
}

}  // namespace
}  // namespace juggler::sim
