// The shipped configs and robot models load with the values they write; `--set` overrides and
// `base:` merging work and are validated like the files.
#include "juggler/cfg/config.hpp"
#include "scratch_dir.hpp"
#include "sim_registry.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

namespace juggler::cfg {
namespace {

namespace fs = std::filesystem;
using testing::sim_of;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string source(const std::string& relative) {
  return std::string(JUGGLER_SOURCE_DIR) + "/" + relative;
}

Config load(const std::string& path, const std::vector<std::string>& overrides = {}) {
  return load_config(path, overrides, testing::sim_registry());
}

// The message of the ConfigError that `load` throws, or "" when it throws none.
template <class Load>
std::string error_of(Load&& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// A fresh directory for one test's files.
fs::path scratch_dir() { return juggler::testing::scratch_dir("juggler_cfg_tests"); }

using juggler::testing::write;

TEST(CfgShipped, SimYamlHoldsTheDefaultDeployment) {
  const Config c = load(source("cfg/sim.yaml"));
  EXPECT_EQ(c.file, source("cfg/sim.yaml"));
  EXPECT_EQ(c.deployment, "sim");
  EXPECT_EQ(sim_of(c).scenario.seed, 1U);
  EXPECT_EQ(c.robot_model, "iiwa7");
  EXPECT_EQ(c.robot_model_file, source("cfg/robots/iiwa7.yaml"));
  EXPECT_EQ(c.robot.name, "iiwa7");
  EXPECT_DOUBLE_EQ(sim_of(c).period_s, 0.001);
  EXPECT_EQ(sim_of(c).scenario.engine, sim::Engine::kSimbody);  // not written: the default
  EXPECT_DOUBLE_EQ(c.duration_s, 60.0);

  EXPECT_EQ(c.law.mode, core::LawMode::kRegulated);  // not written: the default
  EXPECT_DOUBLE_EQ(c.law.Kp, 5.0);
  EXPECT_DOUBLE_EQ(c.law.Kv, 1.0);
  EXPECT_DOUBLE_EQ(c.law.l, 1.8);
  EXPECT_DOUBLE_EQ(c.law.s, 2.0);
  EXPECT_DOUBLE_EQ(c.law.c, 0.5);
  EXPECT_DOUBLE_EQ(c.law.K_theta, 5.0);
  EXPECT_DOUBLE_EQ(c.law.r, 0.5);
  EXPECT_DOUBLE_EQ(c.law.m, 10.0);
  EXPECT_EQ(c.law.center, Eigen::Vector2d(0.88, 0.0));

  const sim::BallParams& ball = sim_of(c).scenario.ball;
  EXPECT_EQ(ball.start_position_m, Eigen::Vector3d(1.05, 0.15, 1.0));
  EXPECT_EQ(ball.start_velocity_mps, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(ball.radius_m, 0.02);
  EXPECT_DOUBLE_EQ(ball.mass_kg, 0.0027);
  EXPECT_DOUBLE_EQ(ball.restitution, 0.85);
  EXPECT_DOUBLE_EQ(ball.drag_coefficient, 0.47);
  EXPECT_DOUBLE_EQ(ball.air_density_kgpm3, 1.2);

  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.latency_s, 0.010);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.noise_m, 0.0015);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.dropout_probability, 0.01);

  // The estimator's model matches the simulated ball.
  EXPECT_NEAR(c.estimator.drag_per_m, sim::drag_per_m(ball), 1e-4);
  EXPECT_DOUBLE_EQ(c.estimator.restitution, ball.restitution);
  EXPECT_DOUBLE_EQ(c.estimator.ball_radius_m, ball.radius_m);
  // Sections not written keep the structs' defaults.
  EXPECT_DOUBLE_EQ(c.ik.velocity_scale, core::IkParams{}.velocity_scale);
  EXPECT_DOUBLE_EQ(c.supervisor.hold_duration_s, core::SupervisorParams{}.hold_duration_s);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.plant.servo_bandwidth_hz,
                   sim::PlantParams{}.servo_bandwidth_hz);
  EXPECT_EQ(c.realtime.mode, RealtimeSettings::Mode::kOff);
  EXPECT_EQ(c.recorder.cycles, 2000);
  EXPECT_EQ(c.recorder.dir, "");
}

TEST(CfgShipped, PaperScenarioChangesOnlyWhatItWrites) {
  const Config sim = load(source("cfg/sim.yaml"));
  const Config c = load(source("cfg/scenarios/paper.yaml"));
  // The arm the paper reproduction was measured on: the paper's start pose as home, the iiwa 7's
  // acceleration limits before issue 19; the rest as the shipped iiwa 7.
  EXPECT_EQ(c.robot_model_file, source("cfg/scenarios/robots/iiwa7-paper.yaml"));
  core::Vec7 paper_pose;
  paper_pose << 0.0, std::numbers::pi / 3, 0.0, -std::numbers::pi / 2, 0.0, -std::numbers::pi / 3,
      0.0;
  EXPECT_TRUE(c.robot.q_home_rad.isApprox(paper_pose, 1e-15));
  EXPECT_DOUBLE_EQ(c.robot.joints[1].qdd_max_rad_s2, 8.57);
  for (std::size_t j = 0; j < c.robot.joints.size(); ++j) {
    EXPECT_EQ(c.robot.joints[j].tau_max_Nm, sim.robot.joints[j].tau_max_Nm);
    EXPECT_EQ(c.robot.joints[j].armature_kgm2, sim.robot.joints[j].armature_kgm2);
    EXPECT_EQ(c.robot.joints[j].link.mass_kg, sim.robot.joints[j].link.mass_kg);
  }
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.radius_m, 0.05);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.mass_kg, 0.005);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.drag_coefficient, 0.0);
  EXPECT_EQ(sim_of(c).scenario.ball.start_position_m, Eigen::Vector3d(1.05, 0.15, 1.0));
  EXPECT_EQ(sim_of(c).scenario.ball.start_velocity_mps, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.rate_hz, 20.0);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.latency_s, 0.0);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.noise_m, 0.0);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.dropout_probability, 0.0);
  EXPECT_DOUBLE_EQ(c.estimator.ball_radius_m, 0.05);
  EXPECT_DOUBLE_EQ(c.estimator.drag_per_m, 0.0);
  // Inherited from sim.yaml, key by key inside the merged sections.
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.restitution, sim_of(sim).scenario.ball.restitution);
  EXPECT_DOUBLE_EQ(c.estimator.restitution, sim.estimator.restitution);
  EXPECT_DOUBLE_EQ(sim_of(c).period_s, 0.001);
  EXPECT_DOUBLE_EQ(c.law.Kp, sim.law.Kp);
  EXPECT_EQ(c.law.center, sim.law.center);
  EXPECT_EQ(sim_of(c).scenario.seed, sim_of(sim).scenario.seed);
}

TEST(CfgRunMode, DefaultsToJuggleAndTheOverrideDependsOnTheMode) {
  const std::string sim = source("cfg/sim.yaml");
  const Config juggle = load(sim);
  EXPECT_EQ(juggle.mode.mode, core::RunMode::kJuggle);
  EXPECT_DOUBLE_EQ(juggle.mode.speed_override, 1.0);
  const Config hold = load(sim, {"control.mode=hold"});
  EXPECT_EQ(hold.mode.mode, core::RunMode::kHold);
  EXPECT_DOUBLE_EQ(hold.mode.speed_override, 1.0);
  const Config home = load(sim, {"control.mode=home"});
  EXPECT_EQ(home.mode.mode, core::RunMode::kHome);
  EXPECT_DOUBLE_EQ(home.mode.speed_override, 0.1);
  EXPECT_DOUBLE_EQ(
      load(sim, {"control.mode=home", "control.speed_override=0.3"}).mode.speed_override, 0.3);
  const Config one = load(sim, {"control.home_max_start_distance_rad=0.25"});
  EXPECT_TRUE((one.mode.home_max_start_distance_rad.array() == 0.25).all());
  EXPECT_EQ(executive_params(home).mode.mode, core::RunMode::kHome);
}

TEST(CfgRunMode, ABadModeOrOverrideIsOneLineNamingTheKey) {
  const std::string sim = source("cfg/sim.yaml");
  EXPECT_EQ(error_of([&] { (void)load(sim, {"control.mode=fly"}); }),
            "--set:0: control.mode: expected one of juggle, hold, home, got fly");
  EXPECT_EQ(error_of([&] { (void)load(sim, {"control.speed_override=1.5"}); }),
            "--set:0: control.speed_override: expected a number in (0, 1], got 1.5");
  EXPECT_EQ(error_of([&] { (void)load(sim, {"control.speed_override=0"}); }),
            "--set:0: control.speed_override: expected a number in (0, 1], got 0");
  EXPECT_NE(error_of([&] {
              (void)load(sim, {"control.home_max_start_distance_rad=[1, 2]"});
            }).find("control.home_max_start_distance_rad: expected a list of 7 numbers"),
            std::string::npos);
}

TEST(CfgShipped, EveryOptionalKeyLandsInItsField) {
  const Config c = load(source("tests/unit/cfg/all_keys.yaml"));
  EXPECT_DOUBLE_EQ(c.duration_s, 12.5);
  EXPECT_EQ(c.mode.mode, core::RunMode::kHome);
  EXPECT_DOUBLE_EQ(c.mode.speed_override, 0.2);
  EXPECT_DOUBLE_EQ(c.mode.home_max_start_distance_rad[6], 0.7);
  EXPECT_DOUBLE_EQ(c.mode.home_tolerance_rad, 0.002);
  EXPECT_DOUBLE_EQ(c.mode.home_settle_s, 0.25);
  EXPECT_EQ(c.law.mode, core::LawMode::kPaper);
  EXPECT_DOUBLE_EQ(c.law.apex_height_m, 0.6);
  EXPECT_DOUBLE_EQ(c.law.Kz, 4.1);
  EXPECT_DOUBLE_EQ(c.law.K_tilt_v, 0.2);
  EXPECT_DOUBLE_EQ(c.law.max_tilt_rad, 0.3);
  EXPECT_FALSE(c.law.intercept);
  EXPECT_DOUBLE_EQ(c.law.intercept_radius_m, 0.07);
  EXPECT_DOUBLE_EQ(c.law.intercept_min_time_s, 0.08);
  EXPECT_DOUBLE_EQ(c.law.intercept_descent, 0.5);
  EXPECT_FALSE(c.law.reach_aware);
  EXPECT_DOUBLE_EQ(c.law.reach_margin_m, 0.03);
  EXPECT_DOUBLE_EQ(c.law.rim_offset_m, 0.08);
  EXPECT_DOUBLE_EQ(c.law.paddle_floor_m, 0.1);
  EXPECT_TRUE(c.law.tilt_lever);
  EXPECT_DOUBLE_EQ(c.law.tilt_lever_accel_max_rad_s2, 3.0);
  EXPECT_FALSE(c.law.tilt_lever_rate_per_mps.isZero());  // the loader's, from the posture LP
  EXPECT_DOUBLE_EQ(c.ik.damping, 0.03);
  EXPECT_DOUBLE_EQ(c.ik.damping_max, 0.25);
  EXPECT_DOUBLE_EQ(c.ik.manipulability_min, 0.006);
  EXPECT_DOUBLE_EQ(c.ik.K_null, 2.5);
  EXPECT_TRUE(c.ik.stroke_direction.isZero());  // stroke_synergy: false
  EXPECT_FALSE(c.ik.saturation);
  EXPECT_DOUBLE_EQ(c.ik.saturation_horizon_s, 0.05);
  EXPECT_FALSE(c.ik.intercept_posture);
  EXPECT_DOUBLE_EQ(c.ik.intercept_K_null, 15.0);
  EXPECT_DOUBLE_EQ(c.ik.position_margin_rad, 0.05);
  EXPECT_DOUBLE_EQ(c.ik.velocity_scale, 0.9);
  EXPECT_DOUBLE_EQ(c.ik.acceleration_scale, 0.8);
  EXPECT_DOUBLE_EQ(c.estimator.gravity_mps2, 9.8);
  EXPECT_DOUBLE_EQ(c.estimator.process_accel_sigma, 0.6);
  EXPECT_DOUBLE_EQ(c.estimator.min_sigma_m, 0.0003);
  EXPECT_DOUBLE_EQ(c.estimator.gate_chi2, 11.3);
  EXPECT_DOUBLE_EQ(c.estimator.lost_after_s, 0.3);
  EXPECT_EQ(c.estimator.reinit_after_rejections, 5);
  EXPECT_DOUBLE_EQ(c.estimator.impact_velocity_sigma, 0.4);
  EXPECT_FALSE(c.estimator.restitution_online);
  EXPECT_EQ(c.estimator.restitution_window, 7);
  EXPECT_DOUBLE_EQ(c.estimator.restitution_min, 0.4);
  EXPECT_DOUBLE_EQ(c.estimator.restitution_max, 0.95);
  EXPECT_FALSE(c.estimator.drag_online);
  EXPECT_EQ(c.estimator.drag_window, 21);
  EXPECT_DOUBLE_EQ(c.estimator.drag_min, -0.2);
  EXPECT_DOUBLE_EQ(c.estimator.drag_max, 0.8);
  EXPECT_DOUBLE_EQ(c.supervisor.homing_speed_scale, 0.3);
  EXPECT_DOUBLE_EQ(c.supervisor.homing_tolerance_rad, 0.006);
  EXPECT_DOUBLE_EQ(c.supervisor.ball_lost_timeout_s, 0.35);
  EXPECT_DOUBLE_EQ(c.supervisor.hold_duration_s, 0.6);
  EXPECT_DOUBLE_EQ(c.supervisor.max_tracking_error_rad, 0.25);
  EXPECT_DOUBLE_EQ(c.supervisor.arm_timeout_s, 0.06);
  EXPECT_DOUBLE_EQ(c.supervisor.drop_height_m, 0.55);
  EXPECT_DOUBLE_EQ(c.supervisor.drop_radius_m, 0.85);
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.air_density_kgpm3, 1.1);
  EXPECT_EQ(sim_of(c).scenario.engine, sim::Engine::kMujoco);
  const sim::PlantParams& plant = sim_of(c).scenario.plant;
  EXPECT_EQ(plant.integrator, sim::PlantParams::Integrator::kRungeKutta2);
  EXPECT_DOUBLE_EQ(plant.integrator_accuracy, 0.002);
  EXPECT_EQ(plant.contact_steps, 30);
  EXPECT_DOUBLE_EQ(plant.contact_stiffness_npm, 2.0e5);
  EXPECT_DOUBLE_EQ(plant.servo_bandwidth_hz, 25.0);
  EXPECT_DOUBLE_EQ(plant.servo_damping_ratio, 0.9);
  EXPECT_DOUBLE_EQ(plant.servo_rate_hz, 2000.0);
  EXPECT_DOUBLE_EQ(plant.hit_debounce_s, 0.004);
  EXPECT_DOUBLE_EQ(plant.floor_z_m, -0.25);
  EXPECT_EQ(c.realtime.mode, RealtimeSettings::Mode::kEnforce);
  EXPECT_EQ(c.realtime.priority, 80);
  EXPECT_EQ(c.realtime.cpu, 1);
  EXPECT_FALSE(c.realtime.lock_memory);
  EXPECT_EQ(c.recorder.cycles, 500);
  EXPECT_EQ(c.recorder.dir, "/tmp/juggler-recorder");
}

TEST(CfgRobotModel, Iiwa7LimitsAreConvertedToRadians) {
  const core::RobotModel m = load_robot_model(source("cfg/robots/iiwa7.yaml"));
  EXPECT_EQ(m.name, "iiwa7");
  const double position_deg[] = {170, 120, 170, 120, 170, 120, 175};
  const double velocity_deg_s[] = {98, 98, 100, 130, 140, 180, 180};
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_DOUBLE_EQ(m.joints[i].q_min_rad, -position_deg[i] * kDeg);
    EXPECT_DOUBLE_EQ(m.joints[i].q_max_rad, position_deg[i] * kDeg);
    EXPECT_DOUBLE_EQ(m.joints[i].qd_max_rad_s, velocity_deg_s[i] * kDeg);
    EXPECT_EQ(m.joints[i].axis, core::Vec3::UnitZ());
  }
  // Already rad/s^2: per joint the lower of Drake's iiwa 14 and iiwa 7 figures (issue 19).
  const double acceleration[] = {8.57, 5.44, 5.69, 11.01, 11.78, 13.76, 13.17};
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    EXPECT_DOUBLE_EQ(m.joints[i].qdd_max_rad_s2, acceleration[i]);
  }
  EXPECT_DOUBLE_EQ(m.joints[0].tau_max_Nm, 176.0);
  EXPECT_EQ(m.joints[1].origin_xyz_m, core::Vec3(0.0, 0.0, 0.183));
  EXPECT_EQ(m.joints[1].origin_rpy_rad, core::Vec3(std::numbers::pi / 2, 0.0, -std::numbers::pi));
  EXPECT_DOUBLE_EQ(m.joints[0].link.mass_kg, 2.7025);
  EXPECT_EQ(m.joints[0].link.com_m, core::Vec3(0.0, -0.0347, 0.113));
  EXPECT_EQ(m.joints[0].link.principal_inertia_kgm2, core::Vec3(0.0171, 0.0163, 0.006));
  EXPECT_DOUBLE_EQ(m.base.mass_kg, 3.863);
  EXPECT_DOUBLE_EQ(m.flange_offset_m, 0.045);
  // The home pose `juggler posture --write` chose (docs/posture.md), to the digit as written.
  core::Vec7 home;
  home << 0.34940255036321005, 1.5272646184605081, 0.80782795526711904, -0.096922435029605694,
      0.76323004410799644, -1.5520660259097911, -1.5472917454441575;
  EXPECT_TRUE(m.q_home_rad.isApprox(home, 1e-15));
}

TEST(CfgRobotModel, PaddleMountIsTheFilesTransform) {
  const core::Paddle p = load_robot_model(source("cfg/robots/iiwa7.yaml")).paddle;
  EXPECT_DOUBLE_EQ(p.radius_m, 0.175);
  EXPECT_DOUBLE_EQ(p.thickness_m, 0.01);
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.1);
  EXPECT_EQ(p.L7_T_paddle.translation(), core::Vec3(0.0, 0.0, 0.25));
  EXPECT_TRUE(
      p.L7_T_paddle.linear().isApprox(core::rpy_to_matrix({0.0, -std::numbers::pi / 2, 0.0})));
  // As the file says: the face normal (paddle z) along link-7 -x, paddle x along link-7 z.
  EXPECT_TRUE((p.L7_T_paddle.linear() * core::Vec3::UnitZ()).isApprox(-core::Vec3::UnitX()));
  EXPECT_TRUE((p.L7_T_paddle.linear() * core::Vec3::UnitX()).isApprox(core::Vec3::UnitZ()));
}

TEST(CfgRobotModel, Iiwa14Loads) {
  const core::RobotModel m = load_robot_model(source("cfg/robots/iiwa14.yaml"));
  EXPECT_EQ(m.name, "iiwa14");
  EXPECT_FALSE(m.has_intercept_posture);  // none written: the IK leans to home alone
  EXPECT_TRUE(load_robot_model(source("cfg/robots/iiwa7.yaml")).has_intercept_posture);
  EXPECT_DOUBLE_EQ(m.joints[0].qd_max_rad_s, 85 * kDeg);
  EXPECT_DOUBLE_EQ(m.joints[0].tau_max_Nm, 320.0);
  EXPECT_EQ(m.joints[1].origin_xyz_m, core::Vec3(0.0, 0.0, 0.2025));
  EXPECT_EQ(load(source("cfg/sim.yaml"), {"robot.model=iiwa14"}).robot.name, "iiwa14");
}

// One defect edited into a copy of iiwa7.yaml.
struct ModelDefect {
  const char* find;
  const char* replace;
  int line_delta;  ///< the error's line minus the line of `find`; -1: line 0
  const char* key;
  const char* phrase;
};

TEST(CfgRobotModel, RejectsBrokenModelFiles) {
  const ModelDefect defects[] = {
      {"position_limit_deg: 170", "position_limit_deg: -170", 0, "joints[0].position_limit_deg",
       "expected a number in (0, 180], got -170"},
      {"axis: [0, 0, 1]", "axis: [0, 0, 0.5]", 0, "joints[0].axis", "expected a unit vector"},
      {"torque_limit_Nm: 176", "torque_limit_Nm: 176\n    torque_limit: 1", 1,
       "joints[0].torque_limit", "unknown key (did you mean torque_limit_Nm?)"},
      // The old spelling (it read as nanometres) is named, not silently taken.
      {"torque_limit_Nm: 176", "torque_limit_nm: 176", 0, "joints[0].torque_limit_nm",
       "renamed to torque_limit_Nm"},
      {"flange_offset_m: 0.045", "", -1, "flange_offset_m", "missing required key"},
      {"inertia_kgm2: [0.02, 0.02, 0.02]", "inertia_kgm2: [0.02, 0.02, 0.05]", 0,
       "base.inertia_kgm2", "at most the sum of the other two"},
      {"home_q_rad: [0.", "home_q_rad: [3.", 0, "home_q_rad[0]", "inside the joint's limits"},
      {"intercept_q_rad: [0.", "intercept_q_rad: [3.", 0, "intercept_q_rad[0]",
       "inside the joint's limits"},
      {"joints:\n", "joints:\n  - name: A0\n", 0, "joints",
       "expected a list of 7 joints, got a list of 8 items"},
  };
  std::ifstream in(source("cfg/robots/iiwa7.yaml"));
  const std::string original{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const fs::path dir = scratch_dir();
  for (const ModelDefect& d : defects) {
    SCOPED_TRACE(d.key);
    std::string text = original;
    const std::size_t at = text.find(d.find);
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string_view(d.find).size(), d.replace);
    const auto find_line =
        static_cast<int>(
            std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n')) +
        1;
    const int line = d.line_delta < 0 ? 0 : find_line + d.line_delta;
    const std::string file = write(dir / "model.yaml", text);
    const std::string error = error_of([&] { (void)load_robot_model(file); });
    EXPECT_EQ(error.rfind(file + ":" + std::to_string(line) + ": " + d.key + ": ", 0), 0U) << error;
    EXPECT_NE(error.find(d.phrase), std::string::npos) << error;
  }
}

TEST(CfgOverride, AppliesYamlValuesOverTheFile) {
  const Config c =
      load(source("cfg/sim.yaml"), {"law.center=[0.9,0]", "sim.camera.rate_hz=50", "law.mode=paper",
                                    "seed=7", "law.Kp=1", "law.Kp=2", "sim.ball={radius_m: 0.03}"});
  EXPECT_EQ(c.law.center, Eigen::Vector2d(0.9, 0.0));
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.camera.rate_hz, 50.0);
  EXPECT_EQ(c.law.mode, core::LawMode::kPaper);
  EXPECT_EQ(sim_of(c).scenario.seed, 7U);
  EXPECT_DOUBLE_EQ(c.law.Kp, 2.0);                            // the later override wins
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.radius_m, 0.03);   // a map merges key by key ...
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.mass_kg, 0.0027);  // ... keeping the file's other keys
}

TEST(CfgIk, AStrokeSynergyWithNoSolutionAtHomeIsAnErrorNotASilentFallback) {
  // A2 too weak to hold the arm at home: the stroke's LP has no solution there. The synergy is on
  // by default, so the config fails, naming the key and the way out; with it off the config loads.
  std::ifstream in(source("cfg/robots/iiwa7.yaml"));
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::size_t a2 = text.find("torque_limit_Nm: 176", text.find("name: A2"));
  ASSERT_NE(a2, std::string::npos);
  text.replace(a2, std::string_view("torque_limit_Nm: 176").size(), "torque_limit_Nm: 5");
  const fs::path dir = scratch_dir();
  const std::string model = write(dir / "weak.yaml", text);
  const std::string error =
      error_of([&] { (void)load(source("cfg/sim.yaml"), {"robot.model=" + model}); });
  EXPECT_NE(error.find("ik.stroke_synergy: expected a home pose at which the stroke's joint "
                       "motion exists, got none"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("ik.stroke_synergy: false"), std::string::npos) << error;
  const Config c =
      load(source("cfg/sim.yaml"), {"robot.model=" + model, "ik.stroke_synergy=false"});
  EXPECT_FALSE(c.ik.stroke_direction.any());
}

TEST(CfgOverride, ResolvesModelPathsFromTheMainConfig) {
  const Config c = load(source("cfg/scenarios/paper.yaml"), {"robot.model=../robots/iiwa14.yaml"});
  EXPECT_EQ(c.robot_model_file, source("cfg/robots/iiwa14.yaml"));
}

TEST(CfgOverride, IsValidatedLikeTheFile) {
  const std::pair<const char*, const char*> cases[] = {
      {"law.kp=3", "--set:0: law.kp: unknown key (did you mean Kp?)"},
      {"law.Kp=-1", "--set:0: law.Kp: expected a number >= 0, got -1"},
      {"law.Kp=fast", "--set:0: law.Kp: expected a number >= 0, got fast"},
      {"law.center=[0.9]",
       "--set:0: law.center: expected a list of 2 numbers, got a list of 1 item"},
      {"law.Kp.x=1", "--set:0: law.Kp: expected a number >= 0, got a map"},
      {"law.Kp", "--set:0: law.Kp: expected key.path=value, got no '='"},
      {"law..Kp=1", "--set:0: law..Kp=1: expected key.path=value, got an empty key name"},
      {"law.center=[0.9,", "--set:0: law.center: expected a YAML value, got [0.9,"},
      {"robot.model=iiwa99",
       "--set:0: robot.model: expected one of iiwa14, iiwa7, or a model file"},
      {"seed=\"3\"", "--set:0: seed: expected an integer >= 0, got the string \"3\""},
      {"law.tilt_lever=maybe", "--set:0: law.tilt_lever: expected true or false, got maybe"},
      {"law.tilt_lever_accel_max_rad_s2=0",
       "--set:0: law.tilt_lever_accel_max_rad_s2: expected a number in (0, 100], got 0"},
      {"law.tilt_lever_accel_max_rad_s2=-5",
       "--set:0: law.tilt_lever_accel_max_rad_s2: expected a number in (0, 100], got -5"},
  };
  for (const auto& [assignment_text, expected] : cases) {
    const std::string assignment = assignment_text;
    const std::string error = error_of([&] { (void)load(source("cfg/sim.yaml"), {assignment}); });
    EXPECT_EQ(error.rfind(expected, 0), 0U) << assignment << " gave: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
}

TEST(CfgEstimator, OnlineRestitutionIsOnByDefaultAndItsBoundsAreValidated) {
  const Config c = load(source("cfg/sim.yaml"));
  EXPECT_TRUE(c.estimator.restitution_online);
  EXPECT_EQ(c.estimator.restitution_window, 9);
  const std::pair<std::vector<std::string>, const char*> cases[] = {
      {{"estimator.restitution_online=maybe"}, "--set:0: estimator.restitution_online: expected"},
      {{"estimator.restitution_window=0"}, "--set:0: estimator.restitution_window: expected"},
      {{"estimator.restitution_window=32"}, "--set:0: estimator.restitution_window: expected"},
      {{"estimator.restitution_max=1.2"}, "--set:0: estimator.restitution_max: expected"},
      {{"estimator.restitution_min=0.9", "estimator.restitution_max=0.8"},
       "--set:0: estimator.restitution_min: expected less than estimator.restitution_max (0.8), "
       "got 0.9"},
      // The prior must be a value the bounds allow (reported where sim.yaml writes it)...
      {{"estimator.restitution_min=0.9"},
       ": estimator.restitution: expected the prior inside [estimator.restitution_min, "
       "estimator.restitution_max] = [0.9, 1], got 0.85"},
  };
  for (const auto& [overrides, expected] : cases) {
    const std::string error = error_of([&] { (void)load(source("cfg/sim.yaml"), overrides); });
    EXPECT_NE(error.find(expected), std::string::npos) << overrides[0] << " gave: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
    if (overrides.size() == 1 && overrides[0] == "estimator.restitution_min=0.9") {
      EXPECT_EQ(error.rfind(source("cfg/sim.yaml") + ":", 0), 0U) << error;  // FILE:LINE
    }
  }
  // ... unless it is not estimated.
  EXPECT_NO_THROW((void)load(source("cfg/sim.yaml"), {"estimator.restitution_min=0.9",
                                                      "estimator.restitution_online=false"}));
}

TEST(CfgEstimator, OnlineDragIsOnByDefaultAndItsBoundsAreValidated) {
  const Config c = load(source("cfg/sim.yaml"));
  EXPECT_TRUE(c.estimator.drag_online);
  EXPECT_EQ(c.estimator.drag_window, 63);
  const std::pair<std::vector<std::string>, const char*> cases[] = {
      {{"estimator.drag_online=maybe"}, "--set:0: estimator.drag_online: expected"},
      {{"estimator.drag_window=0"}, "--set:0: estimator.drag_window: expected"},
      {{"estimator.drag_window=128"}, "--set:0: estimator.drag_window: expected"},
      {{"estimator.drag_max=-0.1"}, "--set:0: estimator.drag_max: expected"},
      {{"estimator.drag_min=-2"}, "--set:0: estimator.drag_min: expected"},
      {{"estimator.drag_min=0.5", "estimator.drag_max=0.4"},
       "--set:0: estimator.drag_min: expected less than estimator.drag_max (0.4), got 0.5"},
      // The prior must be a value the bounds allow (reported where sim.yaml writes it).
      {{"estimator.drag_max=0.1"},
       ": estimator.drag_per_m: expected the prior inside [estimator.drag_min, "
       "estimator.drag_max] = [-0.5, 0.1], got 0.1312"},
  };
  for (const auto& [overrides, expected] : cases) {
    const std::string error = error_of([&] { (void)load(source("cfg/sim.yaml"), overrides); });
    EXPECT_NE(error.find(expected), std::string::npos) << overrides[0] << " gave: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  EXPECT_NO_THROW((void)load(source("cfg/sim.yaml"),
                             {"estimator.drag_max=0.1", "estimator.drag_online=false"}));
}

TEST(CfgEstimator, OnlineRadiusIsOnByDefaultAndItsBoundsAreValidated) {
  const Config c = load(source("cfg/sim.yaml"));
  EXPECT_TRUE(c.estimator.radius_online);
  EXPECT_EQ(c.estimator.radius_window, 15);
  EXPECT_DOUBLE_EQ(c.estimator.radius_min_m, 0.005);
  EXPECT_DOUBLE_EQ(c.estimator.radius_max_m, 0.2);
  const std::pair<std::vector<std::string>, const char*> cases[] = {
      {{"estimator.radius_online=maybe"}, "--set:0: estimator.radius_online: expected"},
      {{"estimator.radius_window=0"}, "--set:0: estimator.radius_window: expected"},
      {{"estimator.radius_window=32"}, "--set:0: estimator.radius_window: expected"},
      {{"estimator.radius_max_m=0.3"}, "--set:0: estimator.radius_max_m: expected"},
      {{"estimator.radius_min_m=-0.01"}, "--set:0: estimator.radius_min_m: expected"},
      {{"estimator.radius_min_m=0.05", "estimator.radius_max_m=0.04"},
       "--set:0: estimator.radius_min_m: expected less than estimator.radius_max_m (0.04), got "
       "0.05"},
      // The prior must be a value the bounds allow (reported where sim.yaml writes it).
      {{"estimator.radius_min_m=0.025"},
       ": estimator.ball_radius_m: expected the prior inside [estimator.radius_min_m, "
       "estimator.radius_max_m] = [0.025, 0.2], got 0.02"},
  };
  for (const auto& [overrides, expected] : cases) {
    const std::string error = error_of([&] { (void)load(source("cfg/sim.yaml"), overrides); });
    EXPECT_NE(error.find(expected), std::string::npos) << overrides[0] << " gave: " << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  EXPECT_NO_THROW((void)load(source("cfg/sim.yaml"),
                             {"estimator.radius_min_m=0.025", "estimator.radius_online=false"}));
}

TEST(CfgBase, ChainsResolvingEachBaseFromItsOwnFile) {
  const fs::path dir = scratch_dir();
  write(dir / "lab" / "middle.yaml", "base: " + source("cfg/sim.yaml") +
                                         "\nsim:\n  ball:\n    start_position: [1.0, 0.0, 1.5]\n"
                                         "law:\n  Kp: 3.0\n");
  const std::string top = write(dir / "top.yaml", "base: lab/middle.yaml\nlaw:\n  Kv: 2.0\n");
  const Config c = load(top);
  EXPECT_EQ(c.file, top);
  EXPECT_EQ(sim_of(c).scenario.ball.start_position_m,
            Eigen::Vector3d(1.0, 0.0, 1.5));  // lists replace
  EXPECT_DOUBLE_EQ(sim_of(c).scenario.ball.radius_m, 0.02);
  EXPECT_DOUBLE_EQ(c.law.Kp, 3.0);
  EXPECT_DOUBLE_EQ(c.law.Kv, 2.0);
  EXPECT_DOUBLE_EQ(c.law.l, 1.8);
  EXPECT_EQ(c.robot_model_file,
            source("cfg/robots/iiwa7.yaml"));  // next to sim.yaml, which wrote it
}

TEST(CfgBase, ErrorsNameTheFileAndLineThatWroteTheKey) {
  const fs::path dir = scratch_dir();
  const std::string middle =
      write(dir / "middle.yaml", "base: " + source("cfg/sim.yaml") + "\n\nlaw:\n  Kv: -2.0\n");
  const std::string top = write(dir / "top.yaml", "base: middle.yaml\nlaw:\n  Kp: 3.0\n");
  EXPECT_EQ(error_of([&] { (void)load(top); }),
            middle + ":4: law.Kv: expected a number >= 0, got -2.0");
  // Written again on top, the key is reported there.
  write(dir / "top.yaml", "base: middle.yaml\nlaw:\n  Kv: -3.0\n");
  EXPECT_EQ(error_of([&] { (void)load(top); }),
            top + ":3: law.Kv: expected a number >= 0, got -3.0");
}

TEST(CfgFile, UnreadableFileIsOneLineError) {
  const std::string missing = source("cfg/no_such_config.yaml");
  EXPECT_EQ(
      error_of([&] { (void)load(missing); }),
      missing + ":0: file: expected a readable YAML file, got " + missing + " (no such file)");
  EXPECT_NE(error_of([&] { (void)load_robot_model(source("cfg")); }).find("not a regular file"),
            std::string::npos);
}

// ---- The data directory: configured, else $JUGGLER_DATA_DIR, else beside the binary ----------

// Sets or clears an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value != nullptr) {
      ::setenv(name, value, 1);
    } else {
      ::unsetenv(name);
    }
  }
  ~ScopedEnv() {
    if (old_) {
      ::setenv(name_, old_->c_str(), 1);
    } else {
      ::unsetenv(name_);
    }
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

TEST(CfgDataDir, FoundBesideTheBinaryWithoutConfiguration) {
  const ScopedEnv no_env(kDataDirEnv, nullptr);
  // This test binary is in build/<preset>/bin; the build copies cfg/'s data beside it.
  const std::string exe_dir = executable_dir();
  ASSERT_FALSE(exe_dir.empty());
  EXPECT_EQ(fs::path(exe_dir).filename(), "bin");
  const std::string beside = data_dir_beside(exe_dir);
  EXPECT_EQ(beside, (fs::path(exe_dir).parent_path() / "share" / "juggler").string());
  EXPECT_EQ(resolve_data_dir(""), beside);
  EXPECT_TRUE(fs::is_regular_file(fs::path(beside) / "robots" / "iiwa7.yaml"));
  EXPECT_EQ(data_dir_beside("/opt/juggler/bin"), "/opt/juggler/share/juggler");
}

TEST(CfgDataDir, ConfiguredDirectoryWinsOverEnvironmentAndBinary) {
  const fs::path dir = scratch_dir();
  fs::create_directories(dir / "configured" / "robots");
  fs::create_directories(dir / "env" / "robots");
  {
    const ScopedEnv env(kDataDirEnv, (dir / "env").c_str());
    EXPECT_EQ(resolve_data_dir((dir / "configured").string()), (dir / "configured").string());
    EXPECT_EQ(resolve_data_dir(""), (dir / "env").string());
    EXPECT_EQ(error_of([&] { (void)resolve_data_dir((dir / "nope").string()); }),
              "--data-dir:0: data_dir: expected an existing directory, got " +
                  (dir / "nope").string() + " (no such directory)");
  }
  const ScopedEnv bad_env(kDataDirEnv, (dir / "nope").c_str());
  EXPECT_EQ(
      error_of([&] { (void)resolve_data_dir(""); }).rfind("$JUGGLER_DATA_DIR:0: data_dir: ", 0),
      0U);
}

TEST(CfgDataDir, BareRobotNamesResolveInTheDataDirectory) {
  const fs::path dir = scratch_dir();
  // A data directory whose iiwa7 is a copy of the shipped one.
  fs::create_directories(dir / "data" / "robots");
  fs::copy_file(source("cfg/robots/iiwa7.yaml"), dir / "data" / "robots" / "iiwa7.yaml");
  // A config with no robots/ folder near it: the name can only come from a data directory.
  const std::string file = write(dir / "elsewhere" / "c.yaml",
                                 "base: " + source("cfg/sim.yaml") + "\nrobot:\n  model: iiwa7\n");
  LoadOptions options;
  options.data_dir = (dir / "data").string();
  const Config c = load_config(file, {}, testing::sim_registry(), options);
  EXPECT_EQ(c.data_dir, (dir / "data").string());
  EXPECT_EQ(c.robot_model_file, (dir / "data" / "robots" / "iiwa7.yaml").string());
  // Without one configured, the binary's data directory (a copy of cfg/, not the source tree).
  const ScopedEnv no_env(kDataDirEnv, nullptr);
  const Config beside = load(file);
  EXPECT_EQ(beside.robot_model_file,
            (fs::path(data_dir_beside(executable_dir())) / "robots" / "iiwa7.yaml").string());
}

}  // namespace
}  // namespace juggler::cfg
