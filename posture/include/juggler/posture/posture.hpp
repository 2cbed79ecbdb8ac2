#pragma once
// `juggler posture`: the face-up posture, over the juggling axis, whose stroke has the most
// vertical acceleration (docs/posture.md). The search seeds a grid of joint configurations,
// pulls each onto the task (paddle centre over the axis, face up; its height free), keeps those
// inside the joint margins, clear of the table and of themselves (capsules) and out of the ball's
// path, judges each by its capacity at the stroke's centre and both ends, and refines the best.
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "juggler/posture/capacity.hpp"

namespace juggler::posture {

struct SearchOptions {
  Eigen::Vector2d axis_m{0.88, 0.0};  ///< the juggling axis (the law's `center`)
  double apex_m = 0.5;                ///< the apex above the paddle: the flight time
  double joint_margin_rad = 0.1745;   ///< kept from every position limit (10 deg)
  double min_height_m = 0.15;         ///< the paddle centre's height range (base frame)
  double max_height_m = 0.60;
  double table_z_m = 0.0;        ///< the surface the base stands on
  double clearance_m = 0.03;     ///< from the table, between links, around the ball's path
  double ball_radius_m = 0.033;  ///< the largest ball the path check keeps clear for
  /// A posture whose `inward_mps2` is below this is rejected: the stroke's capacity is not all
  /// the juggle needs, a start away from the axis needs the paddle to move across (m/s^2).
  double min_inward_mps2 = 0.0;
  CapacityOptions capacity;
  int refine = 6;  ///< distinct best postures refined
  int table = 10;  ///< rows of the table
};

/// One posture judged.
struct Candidate {
  Vec7 q_rad = Vec7::Zero();
  core::Vec3 paddle_m = core::Vec3::Zero();  ///< the paddle centre
  Capacity centre;                           ///< at the posture
  double stroke_half_m = 0.0;                ///< the stroke's reach above and below (m)
  double a_mps2 = 0.0;               ///< the least capacity over the stroke's centre and both ends
  double velocity_needed_mps = 0.0;  ///< a T / 4, T the flight time to the apex and back
  /// The horizontal paddle acceleration toward the base axis (z, the other horizontal direction
  /// and both tilts held) at the posture: the smaller of in and out. What a ball that lands
  /// between the axis and the base needs (paper-starts' inner starts).
  double inward_mps2 = 0.0;
  std::string rejected;  ///< why the posture is out ("" when admissible)
};

/// Pulls `q_seed` onto the task: the paddle centre at (x, y) and, if given, height z, face up.
/// Minimum-norm Newton steps; nothing when it does not converge.
[[nodiscard]] std::optional<Vec7> project(const core::RobotModel& model,
                                          const core::Kinematics& kin, const Vec7& q_seed,
                                          const Eigen::Vector2d& xy_m, std::optional<double> z_m);

/// One posture's figures (capacity at the centre and over the stroke, speed needed) without
/// the admissibility checks: what a run's summary reports for its home pose. `rejected` says
/// only why a figure could not be computed. `ends` (if not null) receives the stroke's ends.
[[nodiscard]] Candidate figures(const core::RobotModel& model, const core::Kinematics& kin,
                                const Vec7& q_rad, const SearchOptions& options,
                                std::array<Vec7, 2>* ends = nullptr);

/// Judges one posture (already on the task) as the search does.
[[nodiscard]] Candidate evaluate(const core::RobotModel& model, const core::Kinematics& kin,
                                 const Vec7& q_rad, const SearchOptions& options);

/// The earliest a joint moving from rest at its speed limit `qd_max` and acceleration limit
/// `qdd_max` covers `distance` (either sign), arriving at any speed.
[[nodiscard]] double earliest_time_s(double distance, double qd_max, double qdd_max);

/// A posture the arm reaches soonest from rest at `q_from`: the paddle centre at (`xy_m`, `z_m`),
/// face up, every joint `margin_rad` inside its position limits, and the time the slowest joint
/// needs to get there at its own limits (earliest_time_s: a lower bound for any path to it).
/// Sampled: `seeds` starts around `q_from` (normal, spread up to 1.5 rad, a fixed generator
/// seeded by `rng_seed`), each pulled onto the task by project(). None when no start converges
/// inside the margins.
struct Arrival {
  Vec7 q_rad = Vec7::Zero();
  double time_s = 0.0;
};
[[nodiscard]] std::optional<Arrival> earliest_posture(
    const core::RobotModel& model, const core::Kinematics& kin, const Vec7& q_from,
    const Eigen::Vector2d& xy_m, double z_m, double margin_rad, int seeds, std::uint64_t rng_seed);

struct SearchResult {
  std::vector<Candidate> best;  ///< admissible, distinct, best first (`options.table` rows)
  std::size_t seeds = 0, on_task = 0, admissible = 0;
};
[[nodiscard]] SearchResult search(const core::RobotModel& model, const SearchOptions& options);

/// The table of candidates, one row each, as `juggler posture` prints it (Markdown).
[[nodiscard]] std::string format_table(const std::vector<Candidate>& rows, double gravity_mps2);

/// `text` (a robot model file) with its `home_q_rad:` line and the comment block above it
/// replaced by `q_rad` and `comment`. Throws std::runtime_error when the file has no such line.
[[nodiscard]] std::string with_home_pose(const std::string& text, const Vec7& q_rad,
                                         const std::string& comment);

}  // namespace juggler::posture
