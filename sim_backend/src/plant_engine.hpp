#pragma once
// Inside sim_backend: what a physics engine implements for `Plant` (plant.hpp), and the pieces
// both engines share: the joint servo's reference and law, hit counting, the contact geometry's
// relative speed. Plain C++17 and Eigen, so that the Simbody translation unit (C++17) includes it.
#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "juggler/core/kinematics.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/sim/contact.hpp"
#include "juggler/sim/plant.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::sim {

inline constexpr double kGravity_mps2 = 9.81;
inline constexpr std::size_t kArmJoints = static_cast<std::size_t>(core::kJoints);

/// The position controller's reference across one period: a straight line from q0 at t0 with
/// velocity v, and a feed-forward acceleration a.
struct ServoSegment {
  double t0_s = 0.0;
  std::array<double, kArmJoints> q0{};
  std::array<double, kArmJoints> v{};
  std::array<double, kArmJoints> a{};
};

/// The robot's own joint position controller, the same for both engines: a digital servo that,
/// at each servo tick, asks for the joint acceleration of a critically damped PD error law plus
/// the feed-forward acceleration; the engine turns that into torque by its own inverse dynamics
/// (with gravity and the armature, as KUKA's controller knows its drives), the torque is clamped
/// to each joint's limit and held until the next tick. It does not know about the ball: contact
/// forces are disturbances to it, as on the real arm.
struct ServoLaw {
  double kp = 0.0;  ///< (rad/s^2)/rad
  double kd = 0.0;  ///< (rad/s^2)/(rad/s)
  std::array<double, kArmJoints> tau_max{};
  int ticks_per_period = 1;

  /// From the scenario's bandwidth, damping ratio and rate and the model's torque limits.
  static ServoLaw from(const core::RobotModel& model, const PlantParams& p,
                       double period_s) noexcept;

  /// Desired acceleration of joint `j` at `t_s` for position `q` and velocity `u`.
  [[nodiscard]] double acceleration(const ServoSegment& seg, std::size_t j, double t_s, double q,
                                    double u) const noexcept {
    const double s = t_s - seg.t0_s;
    const double e = seg.q0[j] + seg.v[j] * s - q;
    const double edot = seg.v[j] - u;
    return seg.a[j] + kp * e + kd * edot;
  }
};

/// Counts hits from the contact state sampled after every accepted internal step: a contact
/// onset is a hit unless it begins less than `debounce_s` after the previous contact ended.
class HitTracker {
 public:
  explicit HitTracker(double debounce_s) noexcept : debounce_s_(debounce_s) {}

  /// The state at time `t_s`: penetration (> 0 overlapping) and the approach speed along the
  /// contact normal relative to the paddle (> 0 closing). `touching` says whether the engine
  /// reports contact (for Simbody: penetration > 0; for MuJoCo: its own collision).
  void sample(double t_s, double penetration_m, double approach_speed_mps, bool touching) noexcept;
  /// Forgets the current contact (a new ball was served).
  void restart() noexcept { in_contact_ = false; }

  [[nodiscard]] std::uint64_t hits() const noexcept { return hits_; }
  [[nodiscard]] bool in_contact() const noexcept { return in_contact_; }
  [[nodiscard]] double penetration_m() const noexcept { return penetration_m_; }
  [[nodiscard]] double impact_speed_mps() const noexcept { return impact_speed_mps_; }
  [[nodiscard]] double rebound_speed_mps() const noexcept { return rebound_speed_mps_; }

 private:
  double debounce_s_;
  bool in_contact_ = false;
  bool ever_contacted_ = false;
  double last_contact_end_s_ = 0.0;
  std::uint64_t hits_ = 0;
  double penetration_m_ = 0.0;
  double approach_speed_mps_ = 0.0;  // at the last sample
  double impact_speed_mps_ = 0.0;
  double rebound_speed_mps_ = 0.0;
};

/// The ball's contact with the paddle from the ball's and the paddle's world states, in the
/// shared geometry (contact.hpp): penetration and the approach speed of the ball toward the
/// paddle's contact point along the normal (> 0 closing). Any thread; no allocation.
struct RelativeContact {
  DiskContact disk;  ///< in the paddle frame
  double approach_speed_mps = 0.0;
};
[[nodiscard]] RelativeContact relative_contact(
    const Eigen::Vector3d& ball_p, const Eigen::Vector3d& ball_v,
    const Eigen::Isometry3d& W_T_paddle, const Eigen::Vector3d& paddle_v,
    const Eigen::Vector3d& paddle_w, double ball_radius_m, const core::Paddle& paddle) noexcept;

/// The state an engine hands back after a step.
struct EngineOutputs {
  core::Vec7 q = core::Vec7::Zero();
  core::Vec7 qdot = core::Vec7::Zero();
  core::Vec7 tau_drive = core::Vec7::Zero();  ///< the drives' torques (the servo's, clamped)
  Eigen::Vector3d ball_p = Eigen::Vector3d::Zero();
  Eigen::Vector3d ball_v = Eigen::Vector3d::Zero();
  Eigen::Isometry3d W_T_paddle = Eigen::Isometry3d::Identity();
  Eigen::Vector3d paddle_v = Eigen::Vector3d::Zero();
  Eigen::Vector3d paddle_w = Eigen::Vector3d::Zero();
};

/// One physics engine behind `Plant`. Built on the main thread; stepped by the plant's owner.
class PlantEngine {
 public:
  explicit PlantEngine(double hit_debounce_s) noexcept : hits(hit_debounce_s) {}
  virtual ~PlantEngine() = default;
  PlantEngine(const PlantEngine&) = delete;
  PlantEngine& operator=(const PlantEngine&) = delete;

  /// Advances from the segment's start by `period_s` (the servo ticking `ticks_per_period`
  /// times), feeding `hits` after every internal step. Returns kNone, or the fault with a
  /// one-line static `detail`. Allocates only if `allocates_in_step()`.
  virtual PlantFault advance(const ServoSegment& seg, double period_s,
                             const char*& detail) noexcept = 0;
  /// Puts the ball at `p` with `v` now (world frame); samples `hits` at the new state.
  virtual void reset_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& v) = 0;
  virtual void read(EngineOutputs& out) const noexcept = 0;
  [[nodiscard]] virtual PlantStats stats() const noexcept = 0;
  [[nodiscard]] virtual ContactParams contact_params() const noexcept = 0;
  [[nodiscard]] virtual bool allocates_in_step() const noexcept = 0;
  [[nodiscard]] virtual core::PaddleKinematics paddle_kinematics(const core::Vec7& q) const = 0;
  /// M + A at q (the arm's joints), and the torques that hold the arm at rest at q.
  [[nodiscard]] virtual Eigen::Matrix<double, core::kJoints, core::kJoints> mass_matrix(
      const core::Vec7& q) const = 0;
  [[nodiscard]] virtual core::Vec7 holding_torque(const core::Vec7& q) const = 0;

  HitTracker hits;  ///< fed by the engine after every internal step
};

/// The engines (sim_backend/src/simbody/, sim_backend/src/mujoco/). The arm at rest at `q0`;
/// `hits` sampled at the initial state. Start-up only; throw std::invalid_argument.
[[nodiscard]] std::unique_ptr<PlantEngine> make_simbody_engine(const core::RobotModel& model,
                                                               const Scenario& scenario,
                                                               double period_s,
                                                               const core::Vec7& q0);
[[nodiscard]] std::unique_ptr<PlantEngine> make_mujoco_engine(const core::RobotModel& model,
                                                              const Scenario& scenario,
                                                              double period_s,
                                                              const core::Vec7& q0);

/// MuJoCo's verdict on the model generated for `model` and `scenario`, without building a plant:
/// nullopt if it loads, else the config key it blames and MuJoCo's message (one line each).
struct ModelRejection {
  std::string key;
  std::string message;
};
[[nodiscard]] std::optional<ModelRejection> check_mujoco_model(const core::RobotModel& model,
                                                               const Scenario& scenario,
                                                               double period_s);

/// Inertia (kg m^2) about the body origin, in body axes, of a body with mass m, centre of mass c
/// and principal inertia diag(I_c) about c along axes rotated by R from the body axes.
[[nodiscard]] Eigen::Matrix3d inertia_about_origin(double m, const Eigen::Vector3d& c,
                                                   const Eigen::Matrix3d& R,
                                                   const Eigen::Vector3d& I_c) noexcept;

/// Link 7's mass properties with the paddle disk welded to it and lumped in: mass, centre of
/// mass (link-7 frame) and inertia about the link-7 origin (link-7 axes).
struct LumpedLink {
  double mass_kg = 0.0;
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_origin_kgm2 = Eigen::Matrix3d::Zero();
};
[[nodiscard]] LumpedLink link_mass_properties(const core::RobotModel& model,
                                              std::size_t j) noexcept;

/// Throws std::invalid_argument unless every joint has a positive link mass and torque limit
/// and an axis, and the ball and plant parameters are usable.
void check_plant_inputs(const core::RobotModel& model, const Scenario& scenario);

}  // namespace juggler::sim
