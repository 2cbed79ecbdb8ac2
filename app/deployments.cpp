#include "deployments.hpp"

#include "juggler/hil/deployment.hpp"
#include "juggler/sim/deployment.hpp"

namespace juggler::app {

cfg::DeploymentRegistry standard_deployments() {
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  registry.add(hil::hil_deployment_entry());
  registry.add(hil::lab_deployment_entry());
  return registry;
}

}  // namespace juggler::app
