#pragma once
// What the simulation plays: the ball, the camera, the plant settings.
#include <Eigen/Core>

#include <cstdint>

namespace juggler::sim {

struct BallParams {
  Eigen::Vector3d start_position_m{1.05, 0.15, 1.0};
  Eigen::Vector3d start_velocity_mps{0.0, 0.0, 0.0};
  double radius_m = 0.02;
  double mass_kg = 0.0027;
  /// Coefficient of restitution of a ball-paddle impact (rebound / impact normal speed, 0..1).
  /// The contact damping is derived from it, so it holds for every impact speed.
  double restitution = 0.85;
  double drag_coefficient = 0.47;  ///< dimensionless Cd of the sphere; 0 turns drag off
  double air_density_kgpm3 = 1.2;
};

struct CameraParams {
  /// Capture rate (Hz). Captures happen at plant step times, so at most one per plant period.
  double rate_hz = 200.0;
  double latency_s = 0.010;  ///< capture to delivery (s); 0 delivers in the same cycle
  double noise_m = 0.0015;   ///< one-sigma Gaussian noise per axis
  double dropout_probability = 0.01;
};

/// The physics engine that steps the plant (`sim.engine`). Simbody is the design's reference;
/// MuJoCo is the fast second engine with its own contact model (sim_backend/README.md).
enum class Engine : std::uint8_t { kSimbody, kMujoco };

/// The engine's name as the config writes it: `simbody`, `mujoco`.
[[nodiscard]] constexpr const char* to_string(Engine e) noexcept {
  return e == Engine::kMujoco ? "mujoco" : "simbody";
}

struct PlantParams {
  /// Simbody only: its error-controlled explicit integrators. Both take one internal step per 1 ms
  /// period away from impacts; RK3 evaluates the dynamics three times per step, RK2 twice
  /// (about 25 % less time per step, same measured restitution and drag). RK2 is the default:
  /// RK3 costs a third more and drops below 10x real time on a loaded machine (docs/results.md).
  enum class Integrator : std::uint8_t { kRungeKutta3, kRungeKutta2 };
  Integrator integrator = Integrator::kRungeKutta2;
  /// Simbody only: relative accuracy of the integrator's error control.
  double integrator_accuracy = 1e-3;
  /// MuJoCo only: its fixed steps per ball-paddle contact while the ball is at or near the paddle
  /// (the contact's half-period pi sqrt(m / k) split this many times; away from the paddle one
  /// step per servo tick).
  int contact_steps = 40;
  /// Ball-paddle normal stiffness (N/m). With the default 2.7 g ball an impact lasts about
  /// 0.5 ms and a 4.5 m/s impact penetrates about 0.7 mm.
  double contact_stiffness_npm = 1.0e5;
  /// Joint servo natural frequency (Hz). The servo is computed-torque with feed-forward, so the
  /// bandwidth sets the rejection of disturbances (impacts, saturation), not the lag.
  double servo_bandwidth_hz = 30.0;
  double servo_damping_ratio = 1.0;
  /// Servo update rate (Hz): the torque is recomputed this often and held in between, at least
  /// once per plant period.
  double servo_rate_hz = 1000.0;
  /// A ball-paddle contact that begins less than this after the previous one ended counts as
  /// the same hit (s).
  double hit_debounce_s = 0.005;
  /// Add each joint's `armature_kgm2` (the model file's reflected rotor inertia) to the arm's
  /// mass-matrix diagonal (docs/armature.md); false: the bare links.
  bool armature = true;
  /// The floor's height in the world (base) frame, m: a ball that reaches it comes to rest there
  /// (a dead floor, both engines). Default: 1 m below the base, the floor under a pedestal; it
  /// must stay below where a drop is judged (0.5 m under the paddle's home height, 0.19 m above
  /// the base at the iiwa 7's home), or a dropped ball would rest where no drop is seen.
  double floor_z_m = -1.0;
};

struct Scenario {
  Engine engine = Engine::kSimbody;
  BallParams ball;
  CameraParams camera;
  PlantParams plant;
  std::uint64_t seed = 1;
};

/// Quadratic drag constant k (1/m) in a = -k |v| v for a sphere.
[[nodiscard]] inline double drag_per_m(const BallParams& b) noexcept {
  constexpr double kPi = 3.14159265358979323846;
  return 0.5 * b.air_density_kgpm3 * b.drag_coefficient * kPi * b.radius_m * b.radius_m / b.mass_kg;
}

}  // namespace juggler::sim
