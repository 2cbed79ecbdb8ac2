#pragma once
// The composition root's run: builds the deployment the config names through the registry, drives
// its lifecycle, runs the executive, scores the run. Knows no backend type.
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/hal/deployment.hpp"
#include "metrics.hpp"

namespace juggler::app {

struct RunOptions {
  double duration_s = 60.0;  ///< on the HAL clock (simulated time in `sim`)
  std::string log_dir;       ///< empty: no CSV / plot
  std::string summary_json;  ///< empty: no JSON file
  bool progress = true;      ///< show progress on stderr
  /// Further telemetry consumers (tests; tools), called from the drain thread after the CSV
  /// writer and the deployment's own. They must outlive the run.
  std::vector<hal::TelemetryConsumer*> telemetry;
};

struct RunResult {
  Summary summary;
  int exit_status = common::kExitOk;
};

/// A backend that could not be built or failed a lifecycle step. `what()` is one line naming the
/// backend and the cause: `sim: configure failed: ...`.
class LifecycleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Builds the deployment `config.deployment` names with its entry in `deployments`, configures
/// and activates its arm and ball source, runs until `duration_s` on the HAL clock, a drop, STOP or
/// an interrupt, deactivates, and returns the summary. Throws LifecycleError (nothing ran, or
/// deactivation failed after a run) and std::runtime_error for other start-up failures.
[[nodiscard]] RunResult run(const cfg::Config& config, const cfg::DeploymentRegistry& deployments,
                            const RunOptions& options);

/// The run on a deployment already built: lifecycle, loop, summary. Same errors as `run`.
[[nodiscard]] RunResult run_deployment(const cfg::Config& config, hal::Deployment& deployment,
                                       const RunOptions& options);

}  // namespace juggler::app
