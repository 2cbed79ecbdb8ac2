#pragma once
// The plant: the arm with its paddle, the joint servo, the ball, contact and air drag, stepped one
// period at a time by one of two physics engines (`Scenario::engine`: Simbody, the reference, or
// MuJoCo). What both engines share is here and in plant.cpp: the servo's reference, hit counting,
// faults, the outputs; each engine is one folder of sim_backend/src/ behind `PlantEngine`.
//
// The engines stay behind a pointer so that users of the plant compile neither's headers.
// Simbody allocates inside its integrator; MuJoCo allocates nothing after construction
// (`allocates_in_step`). Single-threaded: one thread owns a Plant.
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
  Eigen::Vector3d paddle_velocity_mps = Eigen::Vector3d::Zero();  ///< of the paddle origin
  Eigen::Vector3d paddle_angular_velocity_rad_s = Eigen::Vector3d::Zero();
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
  std::uint64_t realizations = 0;     ///< evaluations of the equations of motion
  /// MuJoCo: servo ticks stepped at the fine contact step because the ball was at or near the
  /// paddle; and ticks that found the ball in contact after a coarse step (the look-ahead missed
  /// it: should stay 0). Simbody: 0.
  std::uint64_t contact_ticks = 0;
  std::uint64_t coarse_contact_ticks = 0;
  std::int64_t step_wall_ns = 0;  ///< monotonic-clock time spent inside `step` (ns)
};

/// Why a plant stopped. Once raised, it latches: `step` does nothing more.
enum class PlantFault : std::uint8_t {
  kNone,
  kEngineError,         ///< the engine failed (an exception from Simbody, a MuJoCo error)
  kNonFiniteState,      ///< a joint or ball state became NaN or infinite
  kSingularInertia,     ///< MuJoCo warning: (near) singular inertia matrix
  kContactOverflow,     ///< MuJoCo warning: too many contacts
  kConstraintOverflow,  ///< MuJoCo warning: too many constraints
  kBadPosition,         ///< MuJoCo warning: bad number in qpos (it reset its data)
  kBadVelocity,         ///< MuJoCo warning: bad number in qvel (it reset its data)
  kBadAcceleration,     ///< MuJoCo warning: bad number in qacc (it reset its data)
  kBadControl,          ///< MuJoCo warning: bad number in ctrl
  kCount,
};
inline constexpr std::size_t kPlantFaultKinds = static_cast<std::size_t>(PlantFault::kCount);
/// `none`, `engine_error`, `non_finite_state`, `singular_inertia`, `contact_overflow`,
/// `constraint_overflow`, `bad_position`, `bad_velocity`, `bad_acceleration`, `bad_control`.
[[nodiscard]] const char* to_string(PlantFault f) noexcept;

/// The contact parameters an engine derived from the scenario, for reports and docs.
struct ContactParams {
  double stiffness_npm = 0.0;  ///< Simbody: the spring k; MuJoCo: k as configured
  double damping_ratio = 0.0;  ///< from the configured restitution (one-sided spring-damper)
  /// MuJoCo: solref (negative: stiffness and damping per unit mass, 1/s^2 and 1/s), solimp, and
  /// the fine step near the paddle (s). Simbody: 0.
  double solref[2] = {0.0, 0.0};
  double solimp[5] = {0.0, 0.0, 0.0, 0.0, 0.0};
  double contact_step_s = 0.0;
};

class PlantEngine;  // sim_backend/src/plant_engine.hpp

class Plant {
 public:
  /// Builds the arm from `model` (each joint a revolute joint, link inertias, the paddle disk
  /// welded to link 7), the ball and forces from `scenario`, in `scenario.engine`; the arm starts
  /// at rest at `q_initial_rad`, the ball at the scenario's start state. Start-up only:
  /// allocates and throws std::invalid_argument for a bad period, model or scenario (for
  /// MuJoCo, also when it rejects the model generated for it, naming the config key).
  Plant(const core::RobotModel& model, const Scenario& scenario, double period_s,
        const core::Vec7& q_initial_rad);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  /// The joint positions (rad) the servo should reach one period from now. The servo tracks the
  /// straight line from the previous command to this one across the next step, with feed-forward
  /// velocity and acceleration from their finite differences. Held until the next call.
  void set_command(const core::Vec7& q_cmd_rad) noexcept;

  /// Advances exactly one period (lock-step). Returns false, and latches `fault()`, if the engine
  /// failed, warned (MuJoCo) or the state became non-finite; the outputs then stay those of the
  /// last good step and later calls return false at once. Allocates only if
  /// `allocates_in_step()`; never blocks.
  [[nodiscard]] bool step() noexcept;

  /// Puts the ball at `position_m` with `velocity_mps` (world frame), now. For tests and for
  /// serving a new ball. Not for the loop: Simbody restarts its integrator. Throws
  /// std::invalid_argument for a non-finite position or velocity.
  void reset_ball(const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps);

  [[nodiscard]] Engine engine() const noexcept { return engine_kind_; }
  /// Whether `step` allocates (Simbody: yes, inside its integrator; MuJoCo: no).
  [[nodiscard]] bool allocates_in_step() const noexcept;
  [[nodiscard]] hal::Nanos time_ns() const noexcept {
    return static_cast<hal::Nanos>(steps_) * period_ns_;
  }
  [[nodiscard]] hal::Nanos period_ns() const noexcept { return period_ns_; }
  [[nodiscard]] const core::Vec7& q() const noexcept { return q_; }
  [[nodiscard]] const core::Vec7& qdot() const noexcept { return qdot_; }
  /// Servo torque applied now (N m), inside +-tau_max of each joint.
  [[nodiscard]] const core::Vec7& tau() const noexcept { return tau_; }
  [[nodiscard]] const core::Vec7& q_command() const noexcept { return q_cmd_; }
  [[nodiscard]] const Truth& truth() const noexcept { return truth_; }
  [[nodiscard]] PlantStats stats() const noexcept;
  [[nodiscard]] ContactParams contact_params() const noexcept;
  /// The contact damping ratio derived from the configured restitution.
  [[nodiscard]] double contact_damping_ratio() const noexcept {
    return contact_params().damping_ratio;
  }

  /// The latched fault (kNone while the plant runs), the plant time it was raised at (ns), and a
  /// one-line explanation (static text; "" while none).
  [[nodiscard]] PlantFault fault() const noexcept { return fault_; }
  [[nodiscard]] hal::Nanos fault_time_ns() const noexcept { return fault_time_ns_; }
  [[nodiscard]] const char* fault_detail() const noexcept { return fault_detail_; }

  /// Paddle pose and 6x7 Jacobian at `q_rad` computed by the engine on a scratch state (rows 0-2
  /// linear velocity of the paddle origin, 3-5 angular velocity; world frame), to check the
  /// core's kinematics against. Does not disturb the simulation. Allocates.
  [[nodiscard]] core::PaddleKinematics engine_paddle_kinematics(const core::Vec7& q_rad) const;

  /// The arm's joint-space mass matrix at `q_rad` with the armature on its diagonal (kg m^2), and
  /// the joint torques that hold it still there against gravity (N m), computed by the engine
  /// on a scratch state: to check that both engines were given the same masses, inertias and
  /// armature. Does not disturb the simulation. Allocates.
  [[nodiscard]] Eigen::Matrix<double, core::kJoints, core::kJoints> engine_mass_matrix(
      const core::Vec7& q_rad) const;
  [[nodiscard]] core::Vec7 engine_holding_torque(const core::Vec7& q_rad) const;

 private:
  void refresh_outputs() noexcept;

  std::unique_ptr<PlantEngine> engine_;
  Engine engine_kind_ = Engine::kSimbody;
  hal::Nanos period_ns_ = 0;
  double period_s_ = 0.0;
  std::uint64_t steps_ = 0;
  core::Vec7 q_ = core::Vec7::Zero();
  core::Vec7 qdot_ = core::Vec7::Zero();
  core::Vec7 tau_ = core::Vec7::Zero();
  core::Vec7 q_cmd_ = core::Vec7::Zero();
  core::Vec7 q_seg_start_ = core::Vec7::Zero();  // the command reached at the period's start
  core::Vec7 v_seg_ = core::Vec7::Zero();        // the previous period's reference velocity
  Truth truth_;
  PlantFault fault_ = PlantFault::kNone;
  hal::Nanos fault_time_ns_ = 0;
  const char* fault_detail_ = "";
  std::int64_t step_wall_ns_ = 0;
  double ball_on_floor_z_m_ = 0.0;  // the ball's centre resting on the floor
};

}  // namespace juggler::sim
