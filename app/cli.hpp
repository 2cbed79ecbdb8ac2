#pragma once
// The `juggler` command line, with the deployments it may run passed in (tests register their
// own). What it shares with `juggler-emulator` is juggler/common/cli.hpp. Not real-time code.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/common/cli.hpp"

namespace juggler::app {

/// `juggler ...`. Returns the exit status; writes the summary to stdout and one-line errors to
/// stderr.
[[nodiscard]] int juggler_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::app
