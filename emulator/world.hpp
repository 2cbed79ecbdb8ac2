#pragma once
// The emulated world on the robot's side: the plant (arm, paddle, ball; the engine `sim.engine`
// names) and the camera model sampling it. Stepped one send period at a time by the emulator
// loop; time is plant time (ns since the start of the run). Single-threaded.
#include <cstdint>
#include <span>

#include "juggler/core/robot_model.hpp"
#include "juggler/sim/plant.hpp"
#include "juggler/sim/scenario.hpp"
#include "juggler/sim/sim_camera.hpp"
#include "juggler/sim/sim_clock.hpp"

namespace juggler::emu {

class World {
 public:
  /// The arm starts at rest at `q0_rad`. Start-up only: throws std::invalid_argument.
  World(const core::RobotModel& model, const sim::Scenario& scenario, hal::Nanos period_ns,
        const core::Vec7& q0_rad);

  /// Feeds `q_cmd_rad` to the joint servo, advances the plant one period and lets the camera
  /// sample. Throws std::runtime_error, naming the plant's fault, if the plant fails.
  void step(const core::Vec7& q_cmd_rad);

  /// Puts the ball at `position_m` with `velocity_mps`, now. Restarts the integrator (costly:
  /// not every period).
  void place_ball(const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps) {
    plant_.reset_ball(position_m, velocity_mps);
  }

  /// Camera samples due at the current plant time (oldest first); capture stamps in plant time.
  [[nodiscard]] int poll_ball(std::span<hal::BallObservation> out) noexcept {
    return camera_.poll(out);
  }

  [[nodiscard]] const sim::Plant& plant() const noexcept { return plant_; }
  [[nodiscard]] const sim::CameraStats& camera_stats() const noexcept { return camera_.stats(); }
  [[nodiscard]] hal::Nanos time_ns() const noexcept { return plant_.time_ns(); }

 private:
  sim::Plant plant_;
  sim::SimClock clock_;
  sim::SimCamera camera_;
};

}  // namespace juggler::emu
