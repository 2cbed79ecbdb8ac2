#pragma once
// `juggler campaign`: many simulated episodes with parameters drawn from a seeded distribution
// (a campaign file, cfg/campaigns/*.yaml), run in parallel child processes of `juggler` itself,
// split into shards and merged into one deterministic table (README "Campaigns").
// Not real-time code: everything here allocates and throws.
#include "juggler/cfg/config.hpp"

namespace juggler::episodes {

/// `juggler campaign ...` (argv[0] is "campaign"). Returns the exit status.
int campaign_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::episodes
