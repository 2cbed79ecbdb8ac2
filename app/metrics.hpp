#pragma once
// The run summary of `juggler`: what the README's "Reading the summary" section defines.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "juggler/core/robot_model.hpp"

namespace juggler::app {

/// One cycle as the metrics see it: the ball, hits and measured joint speed (the world's truth in
/// simulation, else the estimate and the measured joints), and the command that left the core.
struct MetricSample {
  double t_s = 0.0;
  core::Vec3 ball_m = core::Vec3::Zero();  ///< ball centre (true, or the estimate)
  std::uint64_t hits = 0;                  ///< ball-paddle impacts so far (true, or estimated)
  core::Vec7 q_cmd = core::Vec7::Zero();
  core::Vec7 qd_cmd = core::Vec7::Zero();
  core::Vec7 qd_measured = core::Vec7::Zero();
  std::int64_t core_step_ns = 0;
  bool command_sent = true;  ///< false for a cycle without a command (e.g. an arm timeout)
  /// False when `ball_m` says nothing (scored from the estimate before it has a track): the ball
  /// figures and the drop check skip the sample.
  bool ball_known = true;
};

struct Summary {
  std::string deployment = "sim";
  /// True: the ball and hit figures come from the world's ground truth (simulation). False: from
  /// the ball estimator (no ground truth in `hil` / `lab`), labelled so in the summary.
  bool scored_from_truth = true;
  bool simulated_time = true;  ///< `sim_time_s` is simulated time (else the HAL clock's)
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  double real_time_factor = 0.0;
  std::uint64_t hits = 0;
  bool dropped = false;
  double time_to_drop_s = -1.0;  ///< < 0: never dropped (JSON null)
  double apex_height_mean_m = 0.0;
  double apex_height_std_m = 0.0;
  std::size_t apex_samples = 0;
  double lateral_rms_m = 0.0;
  double lateral_max_m = 0.0;
  std::size_t lateral_samples = 0;
  double max_joint_velocity_ratio = 0.0;
  double max_measured_joint_velocity_ratio = 0.0;
  std::uint64_t limit_violations = 0;  ///< the command-stream monitor's count (Executive)
  double core_step_ns_median = 0.0;
  double core_step_ns_p99 = 0.0;
  double core_step_ns_max = 0.0;
  std::uint64_t rt_heap_allocations = 0;     ///< whole cycles, core and drivers (must be 0)
  std::uint64_t plant_heap_allocations = 0;  ///< the sim plant's own, counted apart
  std::map<std::string, std::uint64_t> faults;   ///< count by fault kind (all kinds listed)
  std::map<std::string, double> extra;           ///< further figures (estimator counters, ...)
  std::string final_mode;
  bool interrupted = false;  ///< ended early by SIGINT / SIGTERM
};

/// Accumulates the summary cycle by cycle. Not for the real-time thread (it stores samples).
class MetricsRecorder {
 public:
  /// `axis_xy` the juggling axis, `paddle_home_z_m` the paddle's home height, `settle_s` the
  /// time after which hits and flights count (10 s), `expected_cycles` reserves storage.
  MetricsRecorder(const core::RobotModel& model, double period_s, double axis_x, double axis_y,
                  double paddle_home_z_m, double settle_s, std::size_t expected_cycles);

  /// Adds one cycle. Returns true when this cycle detected the drop.
  bool add(const MetricSample& s);

  [[nodiscard]] bool dropped() const noexcept { return summary_.dropped; }
  [[nodiscard]] std::uint64_t hits() const noexcept { return summary_.hits; }
  /// RMS of the lateral distance at hits so far (0 before any counted hit).
  [[nodiscard]] double lateral_rms_so_far() const noexcept;
  /// Lateral distance at the latest hit (m).
  [[nodiscard]] double last_lateral_m() const noexcept { return last_lateral_m_; }

  /// Completes the figures. `faults` by kind, `rt_heap_allocations` from the allocation guard.
  [[nodiscard]] Summary finish(double wall_time_s) const;

 private:
  core::RobotModel model_;
  double period_s_, axis_x_, axis_y_, home_z_, settle_s_;
  Summary summary_;
  std::vector<double> lateral_, apex_;
  std::vector<std::int64_t> step_ns_;
  double flight_start_s_ = -1.0;
  double flight_max_z_ = -1e9;
  double last_lateral_m_ = 0.0;
};

/// The summary as JSON (fields as in the README).
[[nodiscard]] std::string to_json(const Summary& s);
/// The summary for a person, a few lines.
[[nodiscard]] std::string to_text(const Summary& s);

}  // namespace juggler::app
