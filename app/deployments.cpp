#include "deployments.hpp"

#include "juggler/hil/deployment.hpp"
#include "juggler/sim/deployment.hpp"

namespace juggler::app {

cfg::DeploymentRegistry standard_deployments() {
  cfg::DeploymentRegistry registry;
  registry.add(sim::deployment_entry());
  registry.add(hil::hil_deployment_entry());
  registry.add(hil::lab_deployment_entry());
  // ---- hil / lab: register here when drivers/fri and drivers/dds land (issue 6, parts 2-5). ----
  // Each is a cfg::DeploymentEntry from its backend: the reader of its section (`hil:` / `lab:`,
  // with the cfg tree API) and a factory returning a hal::Deployment (FriClient as the arm,
  // DdsBallSource as the ball, the monotonic clock, no ground truth), e.g.
  //   registry.add(hil::deployment_entry());
  //   registry.add(lab::deployment_entry());
  return registry;
}

}  // namespace juggler::app
