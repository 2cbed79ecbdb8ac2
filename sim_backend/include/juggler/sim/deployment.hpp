#pragma once
// The `sim` deployment's factory: the simulated world behind the HAL, with its ground truth.
#include <memory>

#include "juggler/cfg/config.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/sim/backend.hpp"
#include "juggler/sim/sim_config.hpp"

namespace juggler::sim {

/// The simulated arm, camera and lock-step clock over one plant (`sim.engine`), and its truth.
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
  /// Camera, arm and plant figures: `sim_camera_captures`, `sim_camera_dropouts`,
  /// `sim_arm_commands_rejected`, `sim_arm_periods_held`, `sim_engine_mujoco` (1 for MuJoCo, 0
  /// for Simbody), `sim_plant_faults` (0 or 1) and `sim_plant_fault_KIND` for every kind.
  [[nodiscard]] std::vector<std::pair<std::string, double>> statistics() const override;
  /// The plant's fault, named, with its time and the engine's reason; "" if none.
  [[nodiscard]] std::vector<std::string> fault_lines() const override;

  /// The world itself, for tests and benchmarks.
  [[nodiscard]] SimBackend& world() noexcept { return *world_; }

 private:
  void read(hal::GroundTruth& out) const noexcept override;

  std::unique_ptr<SimBackend> world_;
};

/// What only the engine can judge of a read `sim:` section: for `sim.engine: mujoco`, MuJoCo loads
/// the model generated for `robot` and `settings`, and a rejection fails (cfg::ConfigError) at the
/// line of `section`'s `engine` key, naming the key the rejected element came from. Simbody: no
/// check. Start-up only; allocates.
void check_engine_model(const cfg::Map& section, const core::RobotModel& robot,
                        const SimSettings& settings);

/// The factory of the registry: a SimDeployment from a config whose section `sim` read.
[[nodiscard]] std::unique_ptr<hal::Deployment> make_deployment(const cfg::Config& config);

/// The `sim` entry: its section reader (which, for `sim.engine: mujoco`, also has MuJoCo load the
/// model generated for it, so `--check-config` reports a rejection) and its factory.
[[nodiscard]] cfg::DeploymentEntry deployment_entry();

}  // namespace juggler::sim
