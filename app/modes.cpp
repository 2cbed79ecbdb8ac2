#include "modes.hpp"

#include <cstdio>

#include "juggler/cfg/config.hpp"

namespace juggler::app {

void OperationModeLog::consume(const hal::TelemetryRow& row) {
  const int mode = row.cycle.operation_mode;
  if (mode == last_) return;
  last_ = mode;
  std::fprintf(stderr, "juggler: controller operation mode %s (run mode %s)\n",
               hal::to_string(static_cast<hal::OperationMode>(mode)), cfg::to_string(run_mode_));
}

void report_run_mode(Summary& sum, const core::Executive& executive) {
  sum.run_mode = cfg::to_string(executive.run_mode());
  sum.operation_mode = hal::to_string(executive.operation_mode());
  if (executive.run_mode() == core::RunMode::kJuggle) return;
  sum.dropped = false;
  sum.time_to_drop_s = -1.0;
  sum.end_reason = EndReason::kNone;
  sum.time_to_end_s = -1.0;
  if (executive.run_mode() == core::RunMode::kHome) {
    sum.extra["home_reached"] = executive.goal_reached() ? 1.0 : 0.0;
    sum.extra["home_error_rad"] = executive.home_error_rad();
  }
}

std::vector<std::string> refusal_lines(const core::Executive& executive) {
  const core::RobotModel& model = executive.model();
  std::vector<std::string> lines;
  const core::FaultSet& faults = executive.faults();
  char buf[160];
  if (faults.has(core::Fault::kTestOperationMode)) {
    lines.push_back(std::string("juggle refused: the controller is in ") +
                    hal::to_string(executive.operation_mode()) +
                    ", where it caps the speed; juggle runs in AUT only (hold and home run in T1 "
                    "and T2: --mode, control.mode)");
  }
  if (faults.has(core::Fault::kHomeStartTooFar)) {
    const core::ModeParams& mp = executive.mode_params();
    std::string joints;
    for (int i = 0; i < core::kJoints; ++i) {
      const double d = std::abs(executive.start_q()[i] - model.q_home_rad[i]);
      if (!(d > mp.home_max_start_distance_rad[i])) continue;
      std::snprintf(buf, sizeof buf, "%sA%d %.3f rad (at most %.3f)", joints.empty() ? "" : ", ",
                    i + 1, d, mp.home_max_start_distance_rad[i]);
      joints += buf;
    }
    lines.push_back("home refused: the start is too far from home on " + joints +
                    " (control.home_max_start_distance_rad); home checks no collisions: bring "
                    "the arm nearer first");
  }
  return lines;
}

std::optional<std::string> home_not_reached(Summary& sum, const core::Executive& executive) {
  if (executive.run_mode() != core::RunMode::kHome || executive.goal_reached() || sum.interrupted) {
    return std::nullopt;
  }
  sum.end_reason = EndReason::kHomeNotReached;
  sum.time_to_end_s = sum.sim_time_s;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "home not reached in %.1f s: still %.4f rad from home (tolerance %.4f rad, "
                "control.home_tolerance_rad)",
                sum.sim_time_s, executive.home_error_rad(),
                executive.mode_params().home_tolerance_rad);
  return std::string(buf);
}

}  // namespace juggler::app
