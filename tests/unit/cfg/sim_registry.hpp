#pragma once
// The config tests read the `sim` section with sim_backend's reader (juggler_sim_config, which
// does not link Simbody), as `juggler --check-config` does.
#include "juggler/cfg/config.hpp"
#include "juggler/sim/sim_config.hpp"

namespace juggler::cfg::testing {

inline const DeploymentRegistry& sim_registry() {
  static const DeploymentRegistry registry = [] {
    DeploymentRegistry r;
    r.add(sim::section_entry());
    return r;
  }();
  return registry;
}

inline const sim::SimSettings& sim_of(const Config& c) {
  return backend_settings<sim::SimSettings>(c);
}

}  // namespace juggler::cfg::testing
