#include "juggler/sim/deployment.hpp"

namespace juggler::sim {

SimDeployment::SimDeployment(const core::RobotModel& model, const SimSettings& settings)
    : world_(make_backend(model, settings.scenario, settings.period_s)) {}

void SimDeployment::read(hal::GroundTruth& out) const noexcept {
  const Plant& plant = world_->plant;
  const Truth& truth = plant.truth();
  out.stamp = plant.time_ns();
  out.ball_position_m = hal::Vec3::from(truth.ball_position_m);
  out.ball_velocity_mps = hal::Vec3::from(truth.ball_velocity_mps);
  out.hits = truth.hits;
  out.in_contact = truth.in_contact;
  out.qd_measured_rad_s = hal::Vec7::from(plant.qdot());
}

std::vector<std::pair<std::string, double>> SimDeployment::statistics() const {
  const CameraStats& camera = world_->camera.stats();
  const ArmStats& arm = world_->arm.stats();
  return {{"sim_camera_captures", static_cast<double>(camera.captures)},
          {"sim_camera_dropouts", static_cast<double>(camera.dropped)},
          {"sim_arm_commands_rejected", static_cast<double>(arm.rejected_seq + arm.rejected_nonfinite)},
          {"sim_arm_periods_held", static_cast<double>(arm.held)}};
}

std::unique_ptr<hal::Deployment> make_deployment(const cfg::Config& config) {
  return std::make_unique<SimDeployment>(config.robot, cfg::backend_settings<SimSettings>(config));
}

cfg::DeploymentEntry deployment_entry() {
  cfg::DeploymentEntry entry = section_entry();
  entry.make = make_deployment;
  return entry;
}

}  // namespace juggler::sim
