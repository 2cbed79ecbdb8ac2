// The config schema: every key, whether it is required, and its range (README.md lists them).
#include "juggler/cfg/config.hpp"

#include <algorithm>
#include <filesystem>
#include <numbers>

#include "tree.hpp"

namespace juggler::cfg {
namespace {

namespace fs = std::filesystem;
using detail::closed;
using detail::kFraction;
using detail::kNonNegative;
using detail::kPositive;
using detail::kProbability;
using detail::Map;
using detail::Presence;
using detail::Tree;
using detail::up_to;

std::string shipped_models() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(fs::path(default_config_dir()) / "robots", ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::ranges::sort(names);
  std::string out;
  for (const std::string& name : names) out += name + ", ";
  return out;
}

// `robot.model`: a bare name is looked up next to the file that wrote it (the main config for a
// `--set`), then one folder up, then in the shipped configs; a path is relative to that file.
void read_robot_model(const Tree& value, const std::string& config_file, Config& cfg) {
  detail::convert(value, "robot.model", cfg.robot_model);
  const std::string& name = cfg.robot_model;
  const fs::path dir =
      fs::path(value.origin.file == detail::kOverrideFile ? config_file : value.origin.file)
          .parent_path();
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".yaml");
  const std::vector<fs::path> candidates =
      is_path ? std::vector<fs::path>{dir / name}
              : std::vector<fs::path>{dir / "robots" / (name + ".yaml"),
                                      dir / ".." / "robots" / (name + ".yaml"),
                                      fs::path(default_config_dir()) / "robots" / (name + ".yaml")};
  const auto found = std::ranges::find_if(candidates, [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
  });
  if (found == candidates.end()) {
    if (is_path) {
      detail::fail(value.origin, "robot.model",
                   "expected a readable model file, got " + name + " (no file " +
                       candidates.front().lexically_normal().string() + ")");
    }
    detail::fail(value.origin, "robot.model",
                 "expected one of " + shipped_models() + "or a model file path, got " +
                     detail::describe(value));
  }
  cfg.robot_model_file = found->lexically_normal().string();
  cfg.robot = load_robot_model(cfg.robot_model_file);
  if (!is_path && cfg.robot.name != name) {
    detail::fail(
        value.origin, "robot.model",
        "expected " + cfg.robot_model_file + " to define " + name + ", got name " + cfg.robot.name);
  }
}

void read_law(Map& m, core::LawParams& p) {
  m.choice("mode", p.mode,
           {{"paper", core::LawMode::kPaper}, {"regulated", core::LawMode::kRegulated}},
           Presence::kOptional);
  m.required("Kp", p.Kp, kNonNegative);  // eq. (1)
  m.required("Kv", p.Kv, kNonNegative);  // eq. (1)
  m.required("l", p.l, kNonNegative);    // eq. (1)
  m.required("s", p.s, kPositive);
  m.required("c", p.c, kNonNegative);  // eq. (2)
  m.required("K_theta", p.K_theta, kNonNegative);
  m.required("r", p.r, kNonNegative);  // Algorithm 1
  m.required("m", p.m, kNonNegative);  // Algorithm 1
  m.required("center", p.center);
  m.optional("apex_height_m", p.apex_height_m, up_to(5.0));
  m.optional("Kz", p.Kz, kNonNegative);
  m.optional("K_tilt_v", p.K_tilt_v, kNonNegative);
  m.optional("max_tilt_rad", p.max_tilt_rad,
             {.lo = 0.0, .hi = std::numbers::pi / 2, .lo_open = true, .hi_open = true});
}

void read_ik(Map& m, core::IkParams& p) {
  // damping > 0 keeps J J^T + damping^2 I positive definite at every pose: no singular solve.
  m.optional("damping", p.damping, kFraction);
  m.optional("damping_max", p.damping_max, kFraction);
  m.optional("manipulability_min", p.manipulability_min, up_to(1.0));
  m.optional("K_null", p.K_null, kNonNegative);
  m.optional("position_margin_rad", p.position_margin_rad, closed(0.0, 0.5));
  m.optional("velocity_scale", p.velocity_scale, kFraction);
  m.optional("acceleration_scale", p.acceleration_scale, kFraction);
  if (p.damping > p.damping_max) {
    detail::fail(m.where("damping"), "ik.damping",
                 "expected at most ik.damping_max (" + detail::number_text(p.damping_max) +
                     "), got " + detail::number_text(p.damping));
  }
}

void read_estimator(Map& m, core::EstimatorParams& p) {
  m.optional("gravity_mps2", p.gravity_mps2, up_to(20.0));
  m.optional("drag_per_m", p.drag_per_m, closed(0.0, 10.0));
  m.optional("restitution", p.restitution, kFraction);
  m.optional("ball_radius_m", p.ball_radius_m, closed(0.005, 0.2));
  m.optional("process_accel_sigma", p.process_accel_sigma, up_to(100.0));
  m.optional("min_sigma_m", p.min_sigma_m, up_to(0.1));
  m.optional("gate_chi2", p.gate_chi2, up_to(1000.0));
  m.optional("lost_after_s", p.lost_after_s, up_to(10.0));
  m.optional("reinit_after_rejections", p.reinit_after_rejections, closed(1, 1000));
  m.optional("impact_velocity_sigma", p.impact_velocity_sigma, closed(0.0, 10.0));
}

void read_supervisor(Map& m, core::SupervisorParams& p) {
  m.optional("homing_speed_scale", p.homing_speed_scale, kFraction);
  m.optional("homing_tolerance_rad", p.homing_tolerance_rad, up_to(0.1));
  m.optional("ball_lost_timeout_s", p.ball_lost_timeout_s, up_to(10.0));
  m.optional("hold_duration_s", p.hold_duration_s, up_to(10.0));
  m.optional("max_tracking_error_rad", p.max_tracking_error_rad, up_to(1.0));
  m.optional("arm_timeout_s", p.arm_timeout_s, up_to(1.0));
  m.optional("drop_height_m", p.drop_height_m, up_to(5.0));
  m.optional("drop_radius_m", p.drop_radius_m, up_to(5.0));
}

void read_ball(Map& m, sim::BallParams& p) {
  m.required("start_position", p.start_position_m);
  m.required("start_velocity", p.start_velocity_mps);
  m.required("radius_m", p.radius_m, closed(0.005, 0.2));
  m.required("mass_kg", p.mass_kg, closed(0.0005, 1.0));
  m.required("restitution", p.restitution, kFraction);
  m.required("drag_coefficient", p.drag_coefficient, closed(0.0, 2.0));
  m.optional("air_density_kgpm3", p.air_density_kgpm3, closed(0.0, 2.0));
}

void read_plant(Map& m, sim::PlantParams& p) {
  using Integrator = sim::PlantParams::Integrator;
  m.choice("integrator", p.integrator,
           {{"runge_kutta3", Integrator::kRungeKutta3}, {"runge_kutta2", Integrator::kRungeKutta2}},
           Presence::kOptional);
  m.optional("integrator_accuracy", p.integrator_accuracy, up_to(0.1));
  m.optional("contact_stiffness_npm", p.contact_stiffness_npm, up_to(1e9));
  m.optional("servo_bandwidth_hz", p.servo_bandwidth_hz, up_to(100.0));
  m.optional("servo_damping_ratio", p.servo_damping_ratio, up_to(5.0));
  m.optional("servo_rate_hz", p.servo_rate_hz, up_to(1e5));
  m.optional("hit_debounce_s", p.hit_debounce_s, closed(0.0, 0.1));
}

void read_camera(Map& m, sim::CameraParams& p) {
  m.required("rate_hz", p.rate_hz, closed(1.0, 2000.0));
  m.required("latency_s", p.latency_s, closed(0.0, 0.5));
  m.required("noise_m", p.noise_m, closed(0.0, 0.1));
  m.required("dropout_probability", p.dropout_probability, kProbability);
}

}  // namespace

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  Tree root = detail::load_with_base(path);
  for (const std::string& assignment : overrides) detail::apply_override(root, assignment);

  Config cfg;
  cfg.file = path;
  Map top(root, "");
  top.choice("deployment", cfg.deployment, {{"sim", "sim"}}, Presence::kOptional);
  top.required("seed", cfg.scenario.seed, kNonNegative);
  top.section("robot", [&](Map& m) {
    if (const Tree* model = m.take("model", Presence::kRequired)) {
      read_robot_model(*model, path, cfg);
    }
  });
  top.section("control", [&](Map& m) {
    m.required("period_s", cfg.control_period_s, closed(0.0001, 0.1));
    m.optional("duration_s", cfg.duration_s, kPositive);
  });
  top.section("law", [&](Map& m) { read_law(m, cfg.law); });
  top.section("ik", [&](Map& m) { read_ik(m, cfg.ik); });
  top.section("estimator", [&](Map& m) { read_estimator(m, cfg.estimator); });
  top.section("supervisor", [&](Map& m) { read_supervisor(m, cfg.supervisor); });
  top.section("scenario", [&](Map& m) {
    m.section("ball", [&](Map& ball) { read_ball(ball, cfg.scenario.ball); });
    m.section("plant", [&](Map& plant) { read_plant(plant, cfg.scenario.plant); });
  });
  top.section("camera", [&](Map& m) { read_camera(m, cfg.scenario.camera); });
  top.done();
  return cfg;
}

}  // namespace juggler::cfg
