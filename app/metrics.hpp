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
  /// The ball touches the paddle now (ground truth only; false without it).
  bool in_contact = false;
  core::Vec7 q_cmd = core::Vec7::Zero();
  core::Vec7 qd_cmd = core::Vec7::Zero();
  core::Vec7 qd_measured = core::Vec7::Zero();
  std::int64_t core_step_ns = 0;
  bool command_sent = true;  ///< false for a cycle without a command (e.g. an arm timeout)
  /// False when `ball_m` says nothing (scored from the estimate before it has a track): the ball
  /// figures and the drop check skip the sample.
  bool ball_known = true;
};

/// The joint speed of an arm that reports positions only (`hil`, `lab`): the positions
/// differentiated over the states' own stamps. A cycle that took the newer of two queued states
/// spans two robot periods, and one that got no new state keeps the last value, so a missed
/// period is not read as a doubled speed. Stamps closer than half a period are not differenced.
class StampedJointSpeed {
 public:
  explicit StampedJointSpeed(double period_s) noexcept : period_s_(period_s) {}
  /// The state at `stamp_ns`; returns the speed as of it (zero until two states were seen).
  const core::Vec7& update(std::int64_t stamp_ns, const core::Vec7& q) noexcept;

 private:
  double period_s_;
  bool have_prev_ = false;
  std::int64_t stamp_prev_ns_ = 0;
  core::Vec7 q_prev_ = core::Vec7::Zero();
  core::Vec7 qd_ = core::Vec7::Zero();
};

/// Why a run stopped juggling (README "Reading the summary").
enum class EndReason : std::uint8_t {
  kNone,     ///< still juggling when the run ended
  kDropped,  ///< the ball fell 0.5 m below the paddle's home or left 0.8 m from the axis
  kCarried,  ///< one contact lasted longer than kMaxContact_s: the ball rests on / rides the paddle
  kStalled,  ///< a flight after the settle time rose less than half the target apex (a dribble)
  kNoBall,   ///< the run reached its end without a single ball sample accepted (never in sim)
  kHomeNotReached,  ///< `home`: the run reached its duration before the arm settled at home
  /// The ball was refused before any juggle: its predicted landing lay beyond the paddle rim's
  /// reach from the base axis (the arm stayed at home), and it then fell (a drop, relabelled)
  kUnreachable,
};
[[nodiscard]] const char* to_string(EndReason r) noexcept;

/// The verdict's limits (README). One impact: contact onsets closer than the plant's
/// `sim.plant.hit_debounce_s` are one hit. A real impact lasts a few ms (about 0.5 ms for the
/// 2.7 g ball, 4 ms for a 150 g ball on the plant's contact stiffness); a contact (one hit,
/// debounced re-touches included) still going on this long after its onset is a carry.
inline constexpr double kMaxContact_s = 0.1;
/// A flight must rise at least this fraction of `law.apex_height_m`, both above the paddle's
/// home height and above where the flight began.
inline constexpr double kMinApexFraction = 0.5;

struct Summary {
  std::string deployment = "sim";
  std::string run_mode = "juggle";         ///< `control.mode`: juggle, hold or home
  std::string operation_mode = "unknown";  ///< the controller's, last reported: T1, T2, AUT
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
  EndReason end_reason = EndReason::kNone;
  double time_to_end_s = -1.0;     ///< when the juggle ended (any reason); < 0: it did not (null)
  double min_flight_rise_m = 0.0;  ///< lowest flight rise after the settle time (0: none)
  double max_contact_s = 0.0;      ///< longest contact (one hit, debounced re-touches included)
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
  std::uint64_t rt_heap_allocations = 0;        ///< whole cycles, core and drivers (must be 0)
  std::uint64_t plant_heap_allocations = 0;     ///< the sim plant's own, counted apart
  std::map<std::string, std::uint64_t> faults;  ///< count by fault kind (all kinds listed)
  std::map<std::string, double> extra;          ///< further figures (estimator counters, ...)
  /// Further named figures (`realtime_policy`, `flight_recorder_file`, ...); "" is JSON null.
  std::map<std::string, std::string> names;
  std::string final_mode;
  bool interrupted = false;  ///< ended early by SIGINT / SIGTERM
};

/// Accumulates the summary cycle by cycle. Not for the real-time thread (it stores samples).
class MetricsRecorder {
 public:
  /// `axis_xy` the juggling axis, `paddle_home_z_m` the paddle's home height, `settle_s` the
  /// time after which hits and flights count (10 s), `expected_cycles` reserves storage,
  /// `target_apex_m` the law's apex target above the paddle's home (law.apex_height_m).
  MetricsRecorder(const core::RobotModel& model, double period_s, double axis_x, double axis_y,
                  double paddle_home_z_m, double settle_s, std::size_t expected_cycles,
                  double target_apex_m = 0.5);

  /// Adds one cycle. Returns true when this cycle ended the juggle (drop, carry or stall).
  bool add(const MetricSample& s);

  [[nodiscard]] bool dropped() const noexcept { return summary_.dropped; }
  [[nodiscard]] EndReason end_reason() const noexcept { return summary_.end_reason; }
  [[nodiscard]] std::uint64_t hits() const noexcept { return summary_.hits; }
  /// RMS of the lateral distance at hits so far (0 before any counted hit).
  [[nodiscard]] double lateral_rms_so_far() const noexcept;
  /// Lateral distance at the latest hit (m).
  [[nodiscard]] double last_lateral_m() const noexcept { return last_lateral_m_; }

  /// Completes the figures. `faults` by kind, `rt_heap_allocations` from the allocation guard.
  [[nodiscard]] Summary finish(double wall_time_s) const;

 private:
  core::RobotModel model_;
  double axis_x_, axis_y_, home_z_, settle_s_, target_apex_m_;
  Summary summary_;
  std::vector<double> lateral_, apex_;
  std::vector<std::int64_t> step_ns_;
  double flight_start_s_ = -1.0;
  double flight_max_z_ = -1e9;
  double flight_start_z_ = 0.0;
  double hit_onset_s_ = -1.0;  ///< onset of the latest hit (< 0: none yet)
  double min_rise_ = 1e9;
  double last_lateral_m_ = 0.0;
};

/// The summary as JSON (fields as in the README).
[[nodiscard]] std::string to_json(const Summary& s);
/// The summary `to_json` wrote (`simulated_time` is not in it: left true). Throws
/// std::runtime_error for text that is not one.
[[nodiscard]] Summary summary_from_json(const std::string& text);
/// The summary for a person, a few lines.
[[nodiscard]] std::string to_text(const Summary& s);

}  // namespace juggler::app
