#include "juggler/sim/deployment.hpp"

#include <cstdio>

#include "juggler/hal/fields.hpp"
#include "plant_engine.hpp"

namespace juggler::sim {

SimDeployment::SimDeployment(const core::RobotModel& model, const SimSettings& settings)
    : world_(make_backend(model, settings.scenario, settings.period_s)) {}

void SimDeployment::read(hal::GroundTruth& out) const noexcept {
  const Plant& plant = world_->plant;
  const Truth& truth = plant.truth();
  out.stamp_ns = plant.time_ns();
  out.ball_position_m = hal::Vec3::from(truth.ball_position_m);
  out.ball_velocity_mps = hal::Vec3::from(truth.ball_velocity_mps);
  out.hits = truth.hits;
  out.in_contact = truth.in_contact;
  out.qd_measured_rad_s = hal::Vec7::from(plant.qdot());
}

std::vector<std::pair<std::string, double>> SimDeployment::statistics() const {
  const CameraStats& camera = world_->camera.stats();
  const ArmStats& arm = world_->arm.stats();
  const Plant& plant = world_->plant;
  hal::Figures out;
  hal::append_fields(out, "sim_camera_", camera);
  hal::append_fields(out, "sim_arm_", arm);
  out.emplace_back("sim_engine_mujoco", plant.engine() == Engine::kMujoco ? 1.0 : 0.0);
  out.emplace_back("sim_plant_faults", plant.fault() == PlantFault::kNone ? 0.0 : 1.0);
  // Every kind, so that a table of summaries has the same columns whatever happened.
  for (std::size_t k = 1; k < kPlantFaultKinds; ++k) {
    const auto kind = static_cast<PlantFault>(k);
    out.emplace_back(std::string("sim_plant_fault_") + to_string(kind),
                     plant.fault() == kind ? 1.0 : 0.0);
  }
  return out;
}

std::vector<std::string> SimDeployment::fault_lines() const {
  const Plant& plant = world_->plant;
  if (plant.fault() == PlantFault::kNone) return {};
  char buf[256];
  std::snprintf(buf, sizeof buf, "sim: plant fault %s at %.3f s (%s engine): %s",
                to_string(plant.fault()), hal::to_seconds(plant.fault_time_ns()),
                to_string(plant.engine()), plant.fault_detail());
  return {buf};
}

std::unique_ptr<hal::Deployment> make_deployment(const cfg::Config& config) {
  return std::make_unique<SimDeployment>(config.robot, cfg::backend_settings<SimSettings>(config));
}

void check_engine_model(const cfg::Map& section, const core::RobotModel& robot,
                        const SimSettings& settings) {
  if (settings.scenario.engine != Engine::kMujoco) return;
  if (const auto rejected = check_mujoco_model(robot, settings.scenario, settings.period_s)) {
    cfg::fail(section.where("engine"), rejected->key,
              "MuJoCo rejects the model generated for sim.engine mujoco: " + rejected->message);
  }
}

namespace {

/// The section reader, plus what only the engine can judge (check_engine_model).
std::shared_ptr<const cfg::BackendSettings> read_and_check(cfg::Map& section,
                                                           const cfg::Config& common) {
  auto settings = read_settings(section, common);
  check_engine_model(section, common.robot, dynamic_cast<const SimSettings&>(*settings));
  return settings;
}

}  // namespace

cfg::DeploymentEntry deployment_entry() {
  cfg::DeploymentEntry entry = section_entry();
  entry.read = read_and_check;
  entry.make = make_deployment;
  return entry;
}

}  // namespace juggler::sim
