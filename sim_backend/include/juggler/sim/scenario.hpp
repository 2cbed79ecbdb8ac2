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
  double restitution = 0.85;
  double drag_coefficient = 0.47;   ///< dimensionless Cd of the sphere; 0 turns drag off
  double air_density_kgpm3 = 1.2;
};

struct CameraParams {
  double rate_hz = 200.0;
  double latency_s = 0.010;
  double noise_m = 0.0015;           ///< one-sigma Gaussian noise per axis
  double dropout_probability = 0.01;
};

struct PlantParams {
  double integrator_accuracy = 1e-3;
  double contact_stiffness_npm = 1.0e5;  ///< ball-paddle normal stiffness (N/m)
  double servo_bandwidth_hz = 8.0;       ///< joint servo natural frequency
  double servo_damping_ratio = 1.0;
};

struct Scenario {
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
