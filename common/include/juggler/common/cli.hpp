#pragma once
// What the programs' command lines share (`juggler`, its subcommands campaign, tune and replay,
// and `juggler-emulator`): the options they spell the same, the parse that turns a usage error
// into one stderr line and exit 64, a config load that reports its FILE:LINE error the same way.
// Not real-time code.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "juggler/common/exit_codes.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace juggler::common {

// The shared options. Each adds one option to `cli`, bound to the variable
// passed, and returns it; help order is the order they are added in.

/// `--set KEY=VALUE`, repeatable, one value per flag (the value is YAML).
CLI::Option* add_set_option(CLI::App& cli, std::vector<std::string>& overrides);
/// `--seed N`: the run's random seed, over the config's `seed`.
CLI::Option* add_seed_option(CLI::App& cli, std::optional<std::uint64_t>& seed);
/// `--summary FILE`: the run summary as JSON.
CLI::Option* add_summary_option(CLI::App& cli, std::string& file);
/// `--jobs,-j N`, N > 0: parallel child processes (episodes). Start `jobs` at default_jobs().
CLI::Option* add_jobs_option(CLI::App& cli, unsigned& jobs);
/// One job per core (at least one).
[[nodiscard]] unsigned default_jobs();
/// `--data-dir DIR` of a command that runs episodes as child processes: passed to every episode.
CLI::Option* add_episode_data_dir_option(CLI::App& cli, std::string& dir);
/// `--quiet`; `what` is its help text.
CLI::Option* add_quiet_flag(CLI::App& cli, bool& quiet,
                            const std::string& what = "no progress display");

/// Parses argv into `cli`; then runs `check` (may be empty), which throws a CLI::ParseError for
/// what the options alone cannot say. Returns nothing when the command goes on, else its exit
/// status: 0 after --help (printed to stdout), kExitUsage (64) after a usage error, printed
/// to stderr as `PROGRAM: WHAT (try --help)`.
[[nodiscard]] std::optional<int> parse_command_line(CLI::App& cli, int argc, char** argv,
                                                    const char* program,
                                                    const std::function<void()>& check = {});

/// Runs `load` (reading a config, campaign or tune file). Returns nothing when it returns, or
/// kExitUsage when it throws cfg::ConfigError, whose `FILE:LINE: KEY: ...` line it prints to
/// stderr as it is. Other exceptions pass through.
[[nodiscard]] std::optional<int> load_or_usage_error(const std::function<void()>& load);

/// Writes `text` to `file`. False (after printing `PROGRAM: cannot write FILE` to stderr) when
/// the file cannot be written.
[[nodiscard]] bool write_file_or_report(const std::string& file, const std::string& text,
                                        const char* program);

}  // namespace juggler::common
