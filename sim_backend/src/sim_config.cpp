// The `sim:` section schema (README.md lists every key).
#include "juggler/sim/sim_config.hpp"

namespace juggler::sim {
namespace {

using cfg::closed;
using cfg::kFraction;
using cfg::kProbability;
using cfg::Map;
using cfg::Presence;
using cfg::up_to;

void read_ball(Map& m, BallParams& p) {
  m.required("start_position", p.start_position_m);
  m.required("start_velocity", p.start_velocity_mps);
  m.required("radius_m", p.radius_m, closed(0.005, 0.2));
  m.required("mass_kg", p.mass_kg, closed(0.0005, 1.0));
  m.required("restitution", p.restitution, kFraction);
  m.required("drag_coefficient", p.drag_coefficient, closed(0.0, 2.0));
  m.optional("air_density_kgpm3", p.air_density_kgpm3, closed(0.0, 2.0));
}

void read_plant(Map& m, PlantParams& p) {
  using Integrator = PlantParams::Integrator;
  m.choice("integrator", p.integrator,
           {{"runge_kutta3", Integrator::kRungeKutta3}, {"runge_kutta2", Integrator::kRungeKutta2}},
           Presence::kOptional);
  m.optional("integrator_accuracy", p.integrator_accuracy, up_to(0.1));
  m.optional("contact_steps", p.contact_steps, closed(1.0, 1000.0));
  m.optional("contact_stiffness_npm", p.contact_stiffness_npm, up_to(1e9));
  m.optional("servo_bandwidth_hz", p.servo_bandwidth_hz, up_to(100.0));
  m.optional("servo_damping_ratio", p.servo_damping_ratio, up_to(5.0));
  m.optional("servo_rate_hz", p.servo_rate_hz, up_to(1e5));
  m.optional("hit_debounce_s", p.hit_debounce_s, closed(0.0, 0.1));
  m.optional("floor_z_m", p.floor_z_m, closed(-10.0, 10.0));
  m.optional("armature", p.armature);
}

void read_camera(Map& m, CameraParams& p) {
  m.required("rate_hz", p.rate_hz, closed(1.0, 2000.0));
  m.required("latency_s", p.latency_s, closed(0.0, 0.5));
  m.required("noise_m", p.noise_m, closed(0.0, 0.1));
  m.required("dropout_probability", p.dropout_probability, kProbability);
}

}  // namespace

void read_section(Map& section, SimSettings& out) {
  section.required("period_s", out.period_s, closed(0.0001, 0.1));
  section.choice("engine", out.scenario.engine,
                 {{"simbody", Engine::kSimbody}, {"mujoco", Engine::kMujoco}}, Presence::kOptional);
  section.section("ball", [&](Map& m) { read_ball(m, out.scenario.ball); });
  section.section("plant", [&](Map& m) { read_plant(m, out.scenario.plant); });
  section.section("camera", [&](Map& m) { read_camera(m, out.scenario.camera); });
}

std::shared_ptr<const cfg::BackendSettings> read_settings(Map& section, const cfg::Config& common) {
  auto settings = std::make_shared<SimSettings>();
  read_section(section, *settings);
  settings->scenario.seed = common.seed;
  return settings;
}

cfg::DeploymentEntry section_entry() { return {kDeploymentName, read_settings, nullptr, nullptr}; }

}  // namespace juggler::sim
