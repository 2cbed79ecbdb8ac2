#pragma once
// The `sim` deployment's HAL backend in one piece: plant, clock, arm and camera, wired.
#include <memory>

#include "juggler/core/robot_model.hpp"
#include "juggler/sim/plant.hpp"
#include "juggler/sim/scenario.hpp"
#include "juggler/sim/sim_arm.hpp"
#include "juggler/sim/sim_camera.hpp"
#include "juggler/sim/sim_clock.hpp"

namespace juggler::sim {

/// Owns the simulated world and the HAL objects over it. The members refer to each other, so a
/// SimBackend neither copies nor moves; hold it by `make_backend`'s unique_ptr.
struct SimBackend {
  /// The arm starts at rest at `model.q_home_rad`. `end_s` < 0: no end time; otherwise
  /// `arm.await_state` returns kShutdown after the state at `end_s`. Start-up only: allocates and
  /// throws std::invalid_argument for bad parameters.
  SimBackend(const core::RobotModel& model, const Scenario& scenario, double period_s,
             double end_s = -1.0);
  SimBackend(const SimBackend&) = delete;
  SimBackend& operator=(const SimBackend&) = delete;

  Plant plant;
  SimClock clock;
  SimCamera camera;
  SimArm arm;
};

[[nodiscard]] std::unique_ptr<SimBackend> make_backend(const core::RobotModel& model,
                                                       const Scenario& scenario, double period_s,
                                                       double end_s = -1.0);

}  // namespace juggler::sim
