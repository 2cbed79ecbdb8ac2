#pragma once
// The episodes of a campaign: drawn deterministically from its seed and index, and the command
// line that runs one alone.
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "juggler/episodes/spec.hpp"

namespace juggler::episodes {

/// One episode: its index, its seed, and the `--set` overrides that make it; replayable alone
/// with `juggler --config CONFIG --duration D --seed SEED --set ...`.
struct Episode {
  std::uint64_t index = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> sets;  ///< key, value text (in column order)
};

/// Draws episode `index` of `spec` (deterministic: a function of the campaign seed and the index
/// only). `axis_x/y` the law's axis of the base config.
[[nodiscard]] Episode draw_episode(const CampaignSpec& spec, std::uint64_t index, double axis_x,
                                   double axis_y);

/// The config overrides episode `e` runs with, in the order `juggler` applies them: its draws
/// (`KEY=VALUE`), then `extra_sets`. What `juggler campaign` validates before running anything,
/// and the `--set`s of episode_argv.
[[nodiscard]] std::vector<std::string> episode_overrides(
    const Episode& e, const std::vector<std::string>& extra_sets);

/// The command line that runs episode `e` alone: `exe --config CONFIG --duration D --seed SEED`,
/// then episode_overrides(e, extra_sets) as `--set`s.
[[nodiscard]] std::vector<std::string> episode_argv(const std::string& exe,
                                                    const std::string& config_file,
                                                    double duration_s, const Episode& e,
                                                    const std::vector<std::string>& extra_sets,
                                                    const std::string& data_dir);

/// `argv` as one shell command line, each word quoted where the shell would split or expand it.
[[nodiscard]] std::string shell_line(const std::vector<std::string>& argv);

}  // namespace juggler::episodes
