// What the command lines share (cli.hpp). Its own translation unit, apart from juggler_main
// (cli.cpp), so that juggler-emulator links these and not the whole of `juggler`.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <thread>

#include "cli.hpp"
#include "juggler/cfg/tree.hpp"

namespace juggler::app {

CLI::Option* add_set_option(CLI::App& cli, std::vector<std::string>& overrides) {
  return cli.add_option("--set", overrides, "override a config key: key.path=value (value is YAML)")
      ->allow_extra_args(false);
}

CLI::Option* add_seed_option(CLI::App& cli, std::optional<std::uint64_t>& seed) {
  return cli.add_option("--seed", seed, "random seed (overrides `seed`)");
}

CLI::Option* add_summary_option(CLI::App& cli, std::string& file) {
  return cli.add_option("--summary", file, "write the run summary as JSON to this file");
}

CLI::Option* add_jobs_option(CLI::App& cli, unsigned& jobs) {
  return cli.add_option("--jobs,-j", jobs, "parallel episodes (default: the cores)")
      ->check(CLI::PositiveNumber);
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
    return cfg::kExitUsage;
  }
  return std::nullopt;
}

std::optional<int> load_or_usage_error(const std::function<void()>& load) {
  try {
    load();
  } catch (const cfg::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cfg::kExitUsage;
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

}  // namespace juggler::app
