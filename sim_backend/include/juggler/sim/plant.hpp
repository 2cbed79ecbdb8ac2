#pragma once
// The Simbody plant: the arm with its paddle, the joint servo, the ball, contact and air drag.
//
// Simbody stays behind a pointer to an implementation so that users of the plant do not compile
// its headers. The plant is outside the allocation-free core: Simbody allocates inside its
// integrator. Single-threaded: one thread owns a Plant.
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>

#include "juggler/core/kinematics.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/hal/types.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::sim {

/// What really happens in the simulated world, for tests, telemetry and scoring. World frame =
/// the robot base frame.
struct Truth {
  Eigen::Vector3d ball_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Isometry3d W_T_paddle = Eigen::Isometry3d::Identity();
  Eigen::Vector3d paddle_velocity_mps = Eigen::Vector3d::Zero();   ///< of the paddle origin
  Eigen::Vector3d paddle_angular_velocity_radps = Eigen::Vector3d::Zero();
  /// Ball penetration into the paddle at the current time (m); negative = the gap.
  double penetration_m = 0.0;
  std::uint64_t hits = 0;   ///< ball-paddle contact onsets, debounced (one bounce, one hit)
  bool in_contact = false;  ///< the ball overlaps the paddle now
  /// Of the last hit: the ball's speed toward the paddle along the contact normal, relative to
  /// the paddle's contact point, at the last integrator step before the touch (m/s), and its
  /// speed away at the first integrator step after the release (0 until released). Their ratio
  /// is the restitution the contact model delivered.
  double impact_speed_mps = 0.0;
  double rebound_speed_mps = 0.0;
};

/// Integration counters, for performance reports.
struct PlantStats {
  std::uint64_t steps = 0;            ///< plant periods advanced
  std::uint64_t internal_steps = 0;   ///< accepted integrator steps
  std::uint64_t attempted_steps = 0;  ///< integrator steps attempted (accepted + rejected)
  std::uint64_t realizations = 0;     ///< integrator evaluations of the equations of motion
};

class Plant {
 public:
  /// Builds the arm from `model` (each joint a pin, link inertias, the paddle disk welded to link
  /// 7 and lumped into its mass properties), the ball and forces from `scenario`; the arm starts
  /// at rest at `q_initial_rad`, the ball at the scenario's start state. Start-up only: allocates
  /// and throws std::invalid_argument for a bad period or model.
  Plant(const core::RobotModel& model, const Scenario& scenario, double period_s,
        const core::Vec7& q_initial_rad);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// The joint positions (rad) the servo should reach one period from now. The servo tracks the
  /// straight line from the previous command to this one across the next step, with feed-forward
  /// velocity and acceleration from their finite differences. Held until the next call.
  void set_command(const core::Vec7& q_cmd_rad) noexcept;

  /// Advances exactly one period (lock-step). Throws std::runtime_error if Simbody fails.
  void step();

  /// Puts the ball at `position_m` with `velocity_mps` (world frame), now. For tests and for
  /// serving a new ball. Not for the loop: it restarts the integrator.
  void reset_ball(const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps);

  [[nodiscard]] hal::Nanos time_ns() const noexcept { return static_cast<hal::Nanos>(steps_) * period_ns_; }
  [[nodiscard]] hal::Nanos period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] const core::Vec7& q() const noexcept { return q_; }
  [[nodiscard]] const core::Vec7& qdot() const noexcept { return qdot_; }
  /// Servo torque applied now (N m), inside +-tau_max of each joint.
  [[nodiscard]] const core::Vec7& tau() const noexcept { return tau_; }
  [[nodiscard]] const core::Vec7& q_command() const noexcept { return q_cmd_; }
  [[nodiscard]] const Truth& truth() const noexcept { return truth_; }
  [[nodiscard]] PlantStats stats() const noexcept;
  /// The contact damping ratio derived from the configured restitution.
  [[nodiscard]] double contact_damping_ratio() const noexcept;

  /// Paddle pose and 6x7 Jacobian at `q_rad` computed by Simbody on a scratch state (rows 0-2
  /// linear velocity of the paddle origin, 3-5 angular velocity; world frame), to check the
  /// core's kinematics against. Does not disturb the simulation. Allocates.
  [[nodiscard]] core::PaddleKinematics simbody_paddle_kinematics(const core::Vec7& q_rad) const;

 private:
  struct Impl;
  void refresh_outputs();

  std::unique_ptr<Impl> impl_;
  hal::Nanos period_ns_ = 0;
  std::uint64_t steps_ = 0;
  core::Vec7 q_ = core::Vec7::Zero();
  core::Vec7 qdot_ = core::Vec7::Zero();
  core::Vec7 tau_ = core::Vec7::Zero();
  core::Vec7 q_cmd_ = core::Vec7::Zero();
  Truth truth_;
};

}  // namespace juggler::sim
