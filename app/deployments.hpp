#pragma once
// The deployments `juggler` can run, by `deployment:` name.
#include "juggler/cfg/config.hpp"

namespace juggler::app {

/// `sim` (sim_backend). `hil` and `lab` are registered in deployments.cpp when their drivers land.
[[nodiscard]] cfg::DeploymentRegistry standard_deployments();

}  // namespace juggler::app
