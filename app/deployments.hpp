#pragma once
// The deployments `juggler` can run, by `deployment:` name.
#include "juggler/cfg/config.hpp"

namespace juggler::app {

/// `sim` (sim_backend), `hil` and `lab` (drivers/hil: the FRI client and the DDS or CAN ball
/// source).
[[nodiscard]] cfg::DeploymentRegistry standard_deployments();

}  // namespace juggler::app
