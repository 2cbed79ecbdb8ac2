#pragma once
// Runs one `juggler` session in the simulation deployment: the composition root's loop.
#include <optional>
#include <string>

#include "juggler/cfg/config.hpp"
#include "metrics.hpp"

namespace juggler::app {

struct RunOptions {
  double duration_s = 60.0;
  std::string log_dir;      ///< empty: no CSV / plot
  std::string summary_json; ///< empty: no JSON file
  bool progress = true;     ///< show progress on stderr
};

/// Exit statuses of `juggler`.
enum ExitStatus : int { kExitOk = 0, kExitDropped = 1, kExitFault = 2, kExitInterrupted = 130 };

struct RunResult {
  Summary summary;
  int exit_status = kExitOk;
};

/// Builds the simulation backend and the executive from `config`, runs until `duration_s` of
/// simulated time, a drop, or STOP, and returns the summary. Throws std::runtime_error for
/// start-up failures (the caller reports them).
[[nodiscard]] RunResult run_simulation(const cfg::Config& config, const RunOptions& options);

}  // namespace juggler::app
