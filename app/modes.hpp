#pragma once
// What the run mode (`control.mode`: juggle, hold, home) adds to a run's report: the summary's
// fields, the one-line reasons of a refusal, the verdict of a `home` that did not get there.
// Not real-time code: called after the loop.
#include <optional>
#include <string>
#include <vector>

#include "juggler/core/executive.hpp"
#include "juggler/hal/deployment.hpp"
#include "metrics.hpp"

namespace juggler::app {

/// The log's line for the controller's operation mode, `juggler: controller operation mode T1
/// (run mode hold)` on stderr, at the first cycle and at every change; a telemetry consumer (the
/// drain thread writes it, never the loop).
class OperationModeLog final : public hal::TelemetryConsumer {
 public:
  explicit OperationModeLog(core::RunMode run_mode) : run_mode_(run_mode) {}
  void consume(const hal::TelemetryRow& row) override;

 private:
  core::RunMode run_mode_;
  int last_ = -1;  // the mode of the last line written (-1: none yet)
};

/// Fills `run_mode` and `operation_mode`. In `hold` and `home` no ball is played: the juggle's
/// verdicts (dropped, end reason) are cleared, the ball figures stay as measured; `home` adds
/// `home_reached` (0/1) and `home_error_rad` (the last cycle's).
void report_run_mode(Summary& sum, const core::Executive& executive);

/// One line for each refusal the executive latched (juggle in T1 or T2, a home start too far),
/// without the program's name; empty when none.
[[nodiscard]] std::vector<std::string> refusal_lines(const core::Executive& executive);

/// A `home` run that ended (its duration, not a fault or an interrupt) before its goal: sets the
/// verdict (`home_not_reached`) and returns its line; nothing otherwise.
[[nodiscard]] std::optional<std::string> home_not_reached(Summary& sum,
                                                          const core::Executive& executive);

}  // namespace juggler::app
