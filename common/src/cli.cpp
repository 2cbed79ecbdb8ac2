// What the programs' command lines share (juggler/common/cli.hpp).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "juggler/cfg/tree.hpp"
#include "juggler/common/cli.hpp"

namespace juggler::common {

CLI::Option* add_set_option(CLI::App& cli, std::vector<std::string>& overrides) {
  return cli
      .add_option("--set", overrides, "override a config key: key.path=value (value is YAML)")
      ->allow_extra_args(false);
}

namespace {

// A whole number from `min` up, named in one line (CLI11 would take "-3" into an unsigned as
// 18446744073709551613, and its range checks print their upper bound as 1.797...e308).
CLI::Validator whole_number_from(unsigned long long min) {
  return CLI::Validator(
      [min](const std::string& text) -> std::string {
        const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
          return c >= '0' && c <= '9';
        });
        unsigned long long v = 0;
        if (!digits || !CLI::detail::lexical_cast(text, v) || v < min) {
          return "must be a whole number >= " + std::to_string(min) + ", got " + text;
        }
        return {};
      },
      "UINT");
}

}  // namespace

CLI::Option* add_seed_option(CLI::App& cli, std::optional<std::uint64_t>& seed) {
  return cli.add_option("--seed", seed, "random seed (overrides `seed`)")
      ->check(whole_number_from(0));
}

CLI::Option* add_summary_option(CLI::App& cli, std::string& file) {
  return cli.add_option("--summary", file, "write the run summary as JSON to this file");
}

CLI::Option* add_jobs_option(CLI::App& cli, unsigned& jobs) {
  return cli.add_option("--jobs,-j", jobs, "parallel episodes (default: the cores)")
      ->check(whole_number_from(1));
}

unsigned default_jobs() { return std::max(1u, std::thread::hardware_concurrency()); }

CLI::Option* add_episode_data_dir_option(CLI::App& cli, std::string& dir) {
  return cli.add_option("--data-dir", dir, "data directory, passed to every episode");
}

CLI::Option* add_quiet_flag(CLI::App& cli, bool& quiet, const std::string& what) {
  return cli.add_flag("--quiet", quiet, what);
}

std::optional<int> parse_command_line(CLI::App& cli, int argc, char** argv, const char* program,
                                      const std::function<void()>& check) {
  try {
    cli.parse(argc, argv);
    if (check) check();
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::fprintf(stderr, "%s: %s (try --help)\n", program, e.what());
    return kExitUsage;
  }
  return std::nullopt;
}

std::optional<int> load_or_usage_error(const std::function<void()>& load) {
  try {
    load();
  } catch (const cfg::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitUsage;
  }
  return std::nullopt;
}

bool write_file_or_report(const std::string& file, const std::string& text, const char* program) {
  std::ofstream out(file);
  out << text;
  if (!out) {
    std::fprintf(stderr, "%s: cannot write %s\n", program, file.c_str());
    return false;
  }
  return true;
}

}  // namespace juggler::common
