#pragma once
// The `sim` deployment's config section: the arm's period, the ball, the plant, the camera.
// Start-up only; reading allocates and throws cfg::ConfigError. Built without Simbody
// (juggler_sim_config), so programs and tests that only validate configs do not link it.
#include "juggler/cfg/config.hpp"
#include "juggler/cfg/tree.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::sim {

/// The name of the deployment and of its section.
inline constexpr const char* kDeploymentName = "sim";

/// The validated `sim:` section.
struct SimSettings final : cfg::BackendSettings {
  double period_s =
      0.001;          ///< `sim.period_s`: the simulated arm's send period, which paces the loop
  Scenario scenario;  ///< `sim.ball`, `sim.plant`, `sim.camera`; `seed` from the common config
};

/// Reads the keys of a `sim:` section (`section` is that map) into `out`; `seed` is copied into
/// the scenario by the caller. Throws cfg::ConfigError.
void read_section(cfg::Map& section, SimSettings& out);

/// The registry's section reader: read_section plus the common config's seed.
[[nodiscard]] std::shared_ptr<const cfg::BackendSettings> read_settings(cfg::Map& section,
                                                                        const cfg::Config& common);

/// The `sim` entry with its reader only (for programs and tests that validate configs without
/// linking Simbody); `sim::deployment_entry()` (deployment.hpp) adds the factory.
[[nodiscard]] cfg::DeploymentEntry section_entry();

}  // namespace juggler::sim
