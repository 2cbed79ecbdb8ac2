// The config schema: every key, whether it is required, and its range (README.md lists them).
#include "juggler/cfg/config.hpp"
#include "juggler/posture/posture.hpp"

#include <algorithm>
#include <filesystem>
#include <numbers>

#include "juggler/cfg/tree.hpp"

namespace juggler::cfg {
namespace {

namespace fs = std::filesystem;

std::string shipped_models(const std::string& data_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (data_dir.empty()) return "";
  for (const auto& entry : fs::directory_iterator(fs::path(data_dir) / "robots", ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::ranges::sort(names);
  std::string out;
  for (const std::string& name : names) out += name + ", ";
  return out;
}

// `robot.model`: a bare name is looked up next to the file that wrote it (the main config for a
// `--set`), then one folder up, then in the data directory; a path is relative to that file.
void read_robot_model(const Tree& value, const std::string& config_file, Config& cfg) {
  convert(value, "robot.model", cfg.robot_model);
  const std::string& name = cfg.robot_model;
  const fs::path dir =
      fs::path(value.origin.file == kOverrideFile ? config_file : value.origin.file).parent_path();
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".yaml");
  std::vector<fs::path> candidates;
  if (is_path) {
    candidates = {dir / name};
  } else {
    candidates = {dir / "robots" / (name + ".yaml"), dir / ".." / "robots" / (name + ".yaml")};
    if (!cfg.data_dir.empty())
      candidates.push_back(fs::path(cfg.data_dir) / "robots" / (name + ".yaml"));
  }
  const auto found = std::ranges::find_if(candidates, [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec);
  });
  if (found == candidates.end()) {
    if (is_path) {
      fail(value.origin, "robot.model",
           "expected a readable model file, got " + name + " (no file " +
               candidates.front().lexically_normal().string() + ")");
    }
    const std::string models = shipped_models(cfg.data_dir);
    if (models.empty()) {
      fail(value.origin, "robot.model",
           "expected a model file path (no data directory with robots/ was found: --data-dir, $" +
               std::string(kDataDirEnv) + " or <bindir>/../share/juggler), got " + describe(value));
    }
    fail(value.origin, "robot.model",
         "expected one of " + models + "or a model file path, got " + describe(value));
  }
  cfg.robot_model_file = found->lexically_normal().string();
  cfg.robot = load_robot_model(cfg.robot_model_file);
  if (!is_path && cfg.robot.name != name) {
    fail(
        value.origin, "robot.model",
        "expected " + cfg.robot_model_file + " to define " + name + ", got name " + cfg.robot.name);
  }
}

// An estimated quantity's bounds (`estimator.MIN` < `estimator.MAX`) and, when it is estimated
// online, its prior (`estimator.PRIOR`) inside them.
void check_estimated_bounds(Map& m, const std::string& prior_key, const std::string& min_key,
                            const std::string& max_key, double prior, double lo, double hi,
                            bool online) {
  if (lo >= hi) {
    fail(m.where(min_key), "estimator." + min_key,
         "expected less than estimator." + max_key + " (" + number_text(hi) + "), got " +
             number_text(lo));
  }
  if (online && !(prior >= lo && prior <= hi)) {
    fail(m.where(prior_key), "estimator." + prior_key,
         "expected the prior inside [estimator." + min_key + ", estimator." + max_key + "] = [" +
             number_text(lo) + ", " + number_text(hi) + "], got " + number_text(prior));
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
  m.optional("intercept", p.intercept);
  m.optional("intercept_radius_m", p.intercept_radius_m, {.lo = 0.0, .hi = 1.0, .lo_open = true});
  m.optional("intercept_min_time_s", p.intercept_min_time_s,
             {.lo = 0.0, .hi = 1.0, .lo_open = true});
  m.optional("intercept_descent", p.intercept_descent, up_to(5.0));
  m.optional("reach_aware", p.reach_aware);
  m.optional("reach_margin_m", p.reach_margin_m, closed(0.0, 0.5));
  m.optional("rim_offset_m", p.rim_offset_m, closed(0.0, 0.5));
  m.optional("paddle_floor_m", p.paddle_floor_m, closed(-2.0, 2.0));
  m.optional("input_hold", p.input_hold);
  m.optional("tilt_lever", p.tilt_lever);
  m.optional("tilt_lever_accel_max_rad_s2", p.tilt_lever_accel_max_rad_s2, up_to(100.0));
}

void read_ik(Map& m, core::IkParams& p, bool& stroke_synergy, Origin& synergy_at) {
  // damping > 0 keeps J J^T + damping^2 I positive definite at every pose: no singular solve.
  m.choice("mode", p.mode,
           {{"damped", core::IkMode::kDamped}, {"pseudo_inverse", core::IkMode::kPseudoInverse}},
           Presence::kOptional);
  m.optional("damping", p.damping, kFraction);
  m.optional("damping_max", p.damping_max, kFraction);
  m.optional("manipulability_min", p.manipulability_min, up_to(1.0));
  m.optional("K_null", p.K_null, kNonNegative);
  synergy_at = m.where("stroke_synergy");
  m.optional("stroke_synergy", stroke_synergy);
  m.optional("saturation", p.saturation);
  m.optional("saturation_horizon_s", p.saturation_horizon_s, closed(0.0, 1.0));
  m.optional("intercept_posture", p.intercept_posture);
  m.optional("intercept_K_null", p.intercept_K_null, closed(0.0, 100.0));
  m.optional("position_margin_rad", p.position_margin_rad, closed(0.0, 0.5));
  m.optional("velocity_scale", p.velocity_scale, kFraction);
  m.optional("acceleration_scale", p.acceleration_scale, kFraction);
  if (p.damping > p.damping_max) {
    fail(m.where("damping"), "ik.damping",
         "expected at most ik.damping_max (" + number_text(p.damping_max) + "), got " +
             number_text(p.damping));
  }
}

void read_estimator(Map& m, core::EstimatorParams& p) {
  m.optional("gravity_mps2", p.gravity_mps2, up_to(20.0));
  m.optional("drag_per_m", p.drag_per_m, closed(0.0, 10.0));
  m.optional("restitution", p.restitution, kFraction);
  m.optional("restitution_online", p.restitution_online);
  m.optional("restitution_window", p.restitution_window, closed(1, 31));
  m.optional("restitution_min", p.restitution_min, kFraction);
  m.optional("restitution_max", p.restitution_max, kFraction);
  check_estimated_bounds(m, "restitution", "restitution_min", "restitution_max", p.restitution,
                         p.restitution_min, p.restitution_max, p.restitution_online);
  m.optional("drag_online", p.drag_online);
  m.optional("drag_window", p.drag_window, closed(1, 127));
  m.optional("drag_min", p.drag_min, closed(-1.0, 10.0));
  m.optional("drag_max", p.drag_max, closed(0.0, 10.0));
  check_estimated_bounds(m, "drag_per_m", "drag_min", "drag_max", p.drag_per_m, p.drag_min,
                         p.drag_max, p.drag_online);
  m.optional("ball_radius_m", p.ball_radius_m, closed(0.005, 0.2));
  m.optional("radius_online", p.radius_online);
  m.optional("radius_window", p.radius_window, closed(1, 31));
  m.optional("radius_min_m", p.radius_min_m, closed(0.0, 0.2));
  m.optional("radius_max_m", p.radius_max_m, closed(0.005, 0.2));
  check_estimated_bounds(m, "ball_radius_m", "radius_min_m", "radius_max_m", p.ball_radius_m,
                         p.radius_min_m, p.radius_max_m, p.radius_online);
  m.optional("process_accel_sigma", p.process_accel_sigma, up_to(100.0));
  m.optional("min_sigma_m", p.min_sigma_m, up_to(0.1));
  m.optional("gate_chi2", p.gate_chi2, up_to(1000.0));
  m.optional("lost_after_s", p.lost_after_s, up_to(10.0));
  m.optional("reinit_after_rejections", p.reinit_after_rejections, closed(1, 1000));
  m.optional("impact_velocity_sigma", p.impact_velocity_sigma, closed(0.0, 10.0));
  m.optional("init_max_gap_s", p.init_max_gap_s, closed(0.001, 1.0));
  m.optional("restart_after_regressions", p.restart_after_regressions, closed(2, 1000));
}

// `control.mode` and what the mode reads: the speed override (its default depends on the mode)
// and home's distance, tolerance and settle time.
void read_mode(Map& m, core::ModeParams& p) {
  m.choice("mode", p.mode,
           {{kRunModeNames[0], core::RunMode::kJuggle},
            {kRunModeNames[1], core::RunMode::kHold},
            {kRunModeNames[2], core::RunMode::kHome}},
           Presence::kOptional);
  p.speed_override = default_speed_override(p.mode);
  m.optional("speed_override", p.speed_override, kFraction);
  // One distance for every joint, or one per joint.
  const std::string key = "home_max_start_distance_rad";
  if (const Tree* value = m.take(key, Presence::kOptional)) {
    constexpr Range kDistance{.lo = 0.0, .hi = 2.0 * std::numbers::pi, .lo_open = true};
    if (value->kind == Tree::Kind::kList) {
      convert(*value, m.path_of(key), p.home_max_start_distance_rad, kDistance);
    } else {
      double d = 0.0;
      convert(*value, m.path_of(key), d, kDistance);
      p.home_max_start_distance_rad.setConstant(d);
    }
  }
  m.optional("home_tolerance_rad", p.home_tolerance_rad, up_to(0.1));
  m.optional("home_settle_s", p.home_settle_s, closed(0.0, 10.0));
}

void read_supervisor(Map& m, core::SupervisorParams& p) {
  m.optional("homing_speed_scale", p.homing_speed_scale, kFraction);
  m.optional("homing_tolerance_rad", p.homing_tolerance_rad, up_to(0.1));
  m.optional("ball_lost_timeout_s", p.ball_lost_timeout_s, up_to(10.0));
  m.optional("hold_duration_s", p.hold_duration_s, up_to(10.0));
  m.optional("max_tracking_error_rad", p.max_tracking_error_rad, up_to(1.0));
  m.optional("arm_timeout_s", p.arm_timeout_s, up_to(1.0));
  m.optional("max_state_gap_s", p.max_state_gap_s, up_to(10.0));
  m.optional("end_settle_s", p.end_settle_s, closed(0.0, 10.0));
  m.optional("drop_height_m", p.drop_height_m, up_to(5.0));
  m.optional("drop_radius_m", p.drop_radius_m, up_to(5.0));
}

}  // namespace

const char* to_string(core::RunMode mode) noexcept {
  return kRunModeNames[static_cast<std::size_t>(mode)];
}

double default_speed_override(core::RunMode mode) noexcept {
  return mode == core::RunMode::kHome ? 0.1 : 1.0;
}

void DeploymentRegistry::add(DeploymentEntry entry) {
  if (entry.name.empty() || !entry.read) {
    throw std::invalid_argument("a deployment needs a name and a section reader");
  }
  const std::string name = entry.name;
  if (!entries_.emplace(name, std::move(entry)).second) {
    throw std::invalid_argument("deployment " + name + " registered twice");
  }
}

const DeploymentEntry* DeploymentRegistry::find(const std::string& name) const {
  const auto it = entries_.find(name);
  return it == entries_.end() ? nullptr : &it->second;
}

std::vector<std::string> DeploymentRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& entry : entries_) out.push_back(entry.first);
  return out;
}

void read_realtime(Map& m, RealtimeSettings& out) {
  using Mode = RealtimeSettings::Mode;
  m.choice("mode", out.mode,
           {{"off", Mode::kOff}, {"try", Mode::kTry}, {"enforce", Mode::kEnforce}},
           Presence::kOptional);
  m.optional("priority", out.priority, closed(1, 99));
  m.optional("cpu", out.cpu, closed(-1, 1023));
  m.optional("lock_memory", out.lock_memory);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides,
                   const DeploymentRegistry& deployments, const LoadOptions& options) {
  Tree root = load_with_base(path);
  for (const std::string& assignment : overrides) apply_override(root, assignment);

  Config cfg;
  cfg.file = path;
  cfg.data_dir = resolve_data_dir(options.data_dir);
  Map top(root, "");
  if (const Tree* value = top.take("deployment", Presence::kOptional)) {
    const std::vector<std::string> names = deployments.names();
    const std::vector<std::string_view> options_text(names.begin(), names.end());
    cfg.deployment = names[choose(*value, "deployment", options_text)];
    cfg.deployment_origin = value->origin;
  } else {
    cfg.deployment_origin = root.origin;
    if (deployments.find(cfg.deployment) == nullptr) {
      fail(root.origin, "deployment", "missing required key (no default deployment here)");
    }
  }
  top.required("seed", cfg.seed, kNonNegative);
  top.section("robot", [&](Map& m) {
    if (const Tree* model = m.take("model", Presence::kRequired)) {
      read_robot_model(*model, path, cfg);
    }
  });
  top.section("control", [&](Map& m) {
    if (const Tree* moved = m.take("period_s", Presence::kOptional)) {
      fail(moved->origin, "control.period_s",
           "expected the period in the deployment's section (it is the arm's send period: "
           "sim.period_s for sim), got it under control");
    }
    m.optional("duration_s", cfg.duration_s, kPositive);
    read_mode(m, cfg.mode);
  });
  top.section("law", [&](Map& m) { read_law(m, cfg.law); });
  bool stroke_synergy = true;
  Origin synergy_at;
  top.section("ik", [&](Map& m) { read_ik(m, cfg.ik, stroke_synergy, synergy_at); });
  top.section("estimator", [&](Map& m) { read_estimator(m, cfg.estimator); });
  top.section("supervisor", [&](Map& m) { read_supervisor(m, cfg.supervisor); });
  top.section("realtime", [&](Map& m) { read_realtime(m, cfg.realtime); });
  top.section("recorder", [&](Map& m) {
    m.optional("cycles", cfg.recorder.cycles, closed(1, 20000));
    m.optional("dir", cfg.recorder.dir);
  });
  // Sections that moved into the sim section when backends came to own their sections.
  for (const auto& [old_key, new_keys] :
       {std::pair{"scenario", "sim.ball and sim.plant"}, std::pair{"camera", "sim.camera"}}) {
    if (const Tree* moved = top.take(old_key, Presence::kOptional)) {
      fail(moved->origin, old_key,
           std::string("expected ") + new_keys + " (the section moved into the sim section), got " +
               old_key + " at the top level");
    }
  }
  // The other deployments' sections may stay (a config that bases on another); only the chosen
  // one is read.
  for (const std::string& name : deployments.names()) {
    if (name != cfg.deployment) (void)top.take(name, Presence::kOptional);
  }
  top.section(cfg.deployment,
              [&](Map& m) { cfg.backend = deployments.find(cfg.deployment)->read(m, cfg); });
  top.done();
  if ((stroke_synergy || cfg.law.tilt_lever) && cfg.ik.mode == core::IkMode::kDamped) {
    // The synergy's joint motion at the home pose; with the tilt lever, the one with the tilts
    // free within the lever's cap, and the tilt it carries, which the law then lets happen.
    posture::SearchOptions o;
    o.capacity.gravity_mps2 = cfg.estimator.gravity_mps2;
    if (cfg.law.tilt_lever) o.capacity.tilt_accel_max_rad_s2 = cfg.law.tilt_lever_accel_max_rad_s2;
    const posture::Capacity home = posture::vertical_capacity(
        cfg.robot, core::Kinematics(cfg.robot), cfg.robot.q_home_rad, o.capacity);
    if (!home.feasible) {
      // Never a silent fallback to the plain IK: the synergy (on by default) was asked for.
      fail(synergy_at, stroke_synergy ? "ik.stroke_synergy" : "law.tilt_lever",
           "expected a home pose at which the stroke's joint motion exists, got none: gravity "
           "alone exceeds a joint's torque limit at " +
               cfg.robot_model_file +
               "'s home_q_rad (`juggler posture` finds one); ik.stroke_synergy: false and "
               "law.tilt_lever: false run without it");
    }
    if (stroke_synergy) cfg.ik.stroke_direction = home.direction;
    if (cfg.law.tilt_lever) cfg.law.tilt_lever_rate_per_mps = home.tilt_direction;
  }
  if (cfg.backend == nullptr) {
    throw std::logic_error("deployment " + cfg.deployment + ": its reader returned nothing");
  }
  return cfg;
}

}  // namespace juggler::cfg
