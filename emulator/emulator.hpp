#pragma once
// One `juggler-emulator` run: plays a Sunrise controller running an FRI joint-position overlay
// (FriServer) over a Simbody plant stepped in real time, and the ball tracker (the camera model
// published over DDS), with the configured fault injection.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "emulator/emulator_config.hpp"

namespace juggler::emu {

struct EmulatorOptions {
  double duration_s = 0.0;  ///< 0: until SIGINT or SIGTERM
  bool quiet = false;       ///< no session events on stderr
};

/// A session state change as the emulator saw it.
struct SessionEvent {
  double t_s;          ///< seconds into the run
  double monotonic_s;  ///< CLOCK_MONOTONIC (s), to compare with other processes
  std::string from, to;
  std::string quality;                             ///< the quality at the change
  double miss = 0.0, latency = 0.0, jitter = 0.0;  ///< the window's statistics then (fractions)
  int consecutive_misses = 0;
  /// Leaving COMMANDING_ACTIVE: the largest joint displacement of the interpolator from where
  /// the span began (rad), i.e. how far the client moved the arm in it.
  double moved_rad = 0.0;
};

/// One "illegal axis delta" safety stop: the verdict on the answer that fired it.
struct AxisDeltaStop {
  double t_s = 0.0;  ///< seconds into the run (the period it was seen in)
  bool position = false, velocity = false, acceleration = false;  ///< which limits it broke
  double velocity_ratio = 0.0;      ///< the worst joint's |A - p_k| / T / qd_max
  int velocity_joint = 0;           ///< 1-7
  double acceleration_ratio = 0.0;  ///< the worst joint's |A - 2 p_k + p_{k-1}| / T^2 / qdd_max
  int acceleration_joint = 0;
  int position_joint = 0;  ///< 1-7 when `position` (0 otherwise)
};

struct EmulatorSummary {
  double run_time_s = 0.0;           ///< wall time of the loop
  std::uint64_t periods = 0;         ///< send periods served
  std::uint64_t missed_periods = 0;  ///< deadlines the loop was a whole period late for
  double wake_late_mean_us = 0.0, wake_late_max_us = 0.0;
  double time_in_session_s[5] = {};  ///< by fri::Session
  double time_in_quality_s[4] = {};  ///< by fri::Quality
  double commanding_active_s = 0.0;
  double first_commanding_active_s = -1.0;  ///< run time of the first entry (-1: never)
  double ball_released_s = -1.0;            ///< the first release; -1: never
  std::vector<double> ball_releases_s;      ///< every release: one per COMMANDING_ACTIVE session
  std::vector<double> ball_served_s;        ///< run times the ball was put back in (reserve)
  std::uint64_t plant_hits_at_last_serve = 0;
  std::vector<double> hit_times_s;  ///< run time of every paddle impact in the plant
  /// The open COMMANDING_ACTIVE span at the end (-1: none): as SessionEvent::moved_rad.
  double open_span_moved_rad = -1.0;
  std::string final_session, final_quality;
  std::vector<SessionEvent> events;
  std::vector<std::pair<std::string, double>> counters;  ///< server, faults, ball, camera
  std::uint64_t illegal_axis_delta = 0;
  std::vector<AxisDeltaStop> axis_delta_stops;  ///< every stop, in order
  /// The axis-delta check per robot period over the run (every judged answer, the one that fired
  /// a stop included): the worst |A - p_k| / T / qd_max and |A - 2 p_k + p_{k-1}| / T^2 / qdd_max,
  /// overall with its joint (1-7; 0: none judged) and per joint. Against the limits themselves:
  /// a stop fires above `axis_delta_slack` (1 unless configured).
  double axis_delta_peak_velocity_ratio = 0.0;
  int axis_delta_peak_velocity_joint = 0;
  double axis_delta_peak_acceleration_ratio = 0.0;
  int axis_delta_peak_acceleration_joint = 0;
  std::array<double, 7> axis_delta_peak_velocity_ratio_by_joint{};
  std::array<double, 7> axis_delta_peak_acceleration_ratio_by_joint{};
  double axis_delta_slack = 1.0;  ///< `fri.delta_slack` of the run
  /// COMMANDING_ACTIVE periods with no answer applied (the robot held): counted, never judged.
  std::uint64_t held_periods = 0;
  /// The plant's own joint speed, the largest |qdot_i| / limit_i over the run's periods (after
  /// each step): what the arm did, whatever the client measured.
  double max_joint_velocity_ratio = 0.0;
  int max_joint_velocity_joint = 0;  ///< 1-7: the joint of that peak (0: none moved)
  std::string plant_engine;          ///< the physics engine of the plant (`sim.engine`)
  std::string operation_mode;        ///< what the robot reports (`fri.operation_mode`)
  /// The plant's own joints: where they started (`run.start_q_rad`), where they ended, the
  /// largest |q_i(t) - q_i(start)| over the run's periods and joints, and the largest
  /// |q_i(end) - home_i| (rad): what the arm did, whatever the client measured.
  std::array<double, 7> plant_start_q_rad{};
  std::array<double, 7> plant_final_q_rad{};
  double plant_max_excursion_rad = 0.0;
  double plant_final_home_error_rad = 0.0;
  bool interrupted = false;
};

/// Runs until the duration or a signal. Throws std::runtime_error for start-up failures.
[[nodiscard]] EmulatorSummary run_emulator(const EmulatorConfig& config,
                                           const EmulatorOptions& options);

[[nodiscard]] std::string to_text(const EmulatorSummary& s);
[[nodiscard]] std::string to_json(const EmulatorSummary& s);

}  // namespace juggler::emu
