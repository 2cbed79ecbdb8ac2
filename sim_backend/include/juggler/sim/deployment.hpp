#pragma once
// The `sim` deployment's factory: the Simbody world behind the HAL, with its ground truth.
#include <memory>

#include "juggler/cfg/config.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/sim/backend.hpp"
#include "juggler/sim/sim_config.hpp"

namespace juggler::sim {

/// The simulated arm, camera and lock-step clock over one Simbody plant, and the plant's truth.
class SimDeployment final : public hal::Deployment, private hal::GroundTruthView {
 public:
  /// Builds the world: the arm at rest at `model.q_home_rad`, the ball at its start. Start-up
  /// only: allocates; throws std::invalid_argument for bad parameters.
  SimDeployment(const core::RobotModel& model, const SimSettings& settings);

  [[nodiscard]] std::string_view backend() const noexcept override { return kDeploymentName; }
  [[nodiscard]] hal::Arm& arm() noexcept override { return world_->arm; }
  [[nodiscard]] hal::BallSource& ball() noexcept override { return world_->camera; }
  [[nodiscard]] const hal::Clock& clock() const noexcept override { return world_->clock; }
  [[nodiscard]] const hal::GroundTruthView* ground_truth() const noexcept override { return this; }
  [[nodiscard]] bool simulated_time() const noexcept override { return true; }
  /// Camera and arm counters: `sim_camera_captures`, `sim_camera_dropouts`,
  /// `sim_arm_commands_rejected`, `sim_arm_periods_held`.
  [[nodiscard]] std::vector<std::pair<std::string, double>> statistics() const override;

  /// The world itself, for tests and benchmarks.
  [[nodiscard]] SimBackend& world() noexcept { return *world_; }

 private:
  void read(hal::GroundTruth& out) const noexcept override;

  std::unique_ptr<SimBackend> world_;
};

/// The factory of the registry: a SimDeployment from a config whose section `sim` read.
[[nodiscard]] std::unique_ptr<hal::Deployment> make_deployment(const cfg::Config& config);

/// The `sim` entry: its section reader and its factory.
[[nodiscard]] cfg::DeploymentEntry deployment_entry();

}  // namespace juggler::sim
