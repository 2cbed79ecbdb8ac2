#pragma once
// The `juggler` command line, with the deployments it may run passed in (tests register their
// own). Returns the exit status; writes the summary to stdout and one-line errors to stderr.
#include "juggler/cfg/config.hpp"

namespace juggler::app {

[[nodiscard]] int juggler_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::app
