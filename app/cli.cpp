// The `juggler` command line: parses it, loads and validates the config, runs the deployment it
// names, reports.
#include "cli.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "campaign.hpp"
#include "replay.hpp"
#include "run.hpp"
#include "tune.hpp"

namespace juggler::app {

int juggler_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  if (argc > 1 && std::string(argv[1]) == "campaign") {
    try {
      return campaign_main(argc - 1, argv + 1, deployments);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler campaign: %s\n", e.what());
      return kExitFault;
    }
  }
  if (argc > 1 && std::string(argv[1]) == "tune") {
    try {
      return tune_main(argc - 1, argv + 1, deployments);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler tune: %s\n", e.what());
      return kExitFault;
    }
  }
  CLI::App cli{"juggler: KUKA LBR iiwa paddle-juggling controller (see README.md)"};
  std::string config_file, check_file, summary_file, log_dir, data_dir;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  bool quiet = false;
  auto* config_opt = cli.add_option("--config", config_file, "config file (YAML)");
  auto* check_opt =
      cli.add_option("--check-config", check_file, "validate a config file and exit");
  cli.add_option("--duration", duration,
                 "seconds to run on the HAL clock, simulated in sim (default control.duration_s)")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            // CLI11's own range check prints the upper bound as 1.797...e308.
            double v = 0.0;
            if (!CLI::detail::lexical_cast(text, v) || !(v > 0.0) || !std::isfinite(v)) {
              return "must be a finite number > 0, got " + text;
            }
            return {};
          },
          "> 0"));
  cli.add_option("--seed", seed, "random seed (overrides `seed`)");
  cli.add_option("--set", overrides, "override a config key: key.path=value (value is YAML)")
      ->allow_extra_args(false);
  cli.add_option("--summary", summary_file, "write the run summary as JSON to this file");
  cli.add_option("--log", log_dir, "write CSV telemetry and a PNG plot into this directory");
  cli.add_option("--data-dir", data_dir,
                 "data directory (robot models ...); default $JUGGLER_DATA_DIR, else "
                 "<bindir>/../share/juggler");
  cli.add_flag("--quiet", quiet, "no progress display");
  config_opt->excludes(check_opt);
  std::string replay_dir, replay_config;
  CLI::App* replay = cli.add_subcommand(
      "replay", "rewrite DIR/replay.html from DIR/telemetry.csv and DIR/run.json");
  replay->add_option("DIR", replay_dir, "a directory written by --log")->required();
  replay->add_option("--config", replay_config, "take the robot and the axis from this config "
                                                "instead of DIR/run.json");
  try {
    cli.parse(argc, argv);
    if (config_file.empty() && check_file.empty() && !replay->parsed()) {
      throw CLI::RequiredError("--config or --check-config");
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);  // --help
    std::fprintf(stderr, "juggler: %s (try --help)\n", e.what());
    return cfg::kExitUsage;
  }

  if (replay->parsed()) return replay_command(replay_dir, replay_config, deployments);

  cfg::Config config;
  try {
    std::vector<std::string> all = overrides;
    if (seed) all.push_back("seed=" + std::to_string(*seed));
    cfg::LoadOptions load;
    load.data_dir = data_dir;
    config = cfg::load_config(check_file.empty() ? config_file : check_file, all, deployments, load);
  } catch (const cfg::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cfg::kExitUsage;
  }
  if (!check_file.empty()) {
    std::printf("%s: ok (robot %s from %s, deployment %s)\n", check_file.c_str(),
                config.robot.name.c_str(), config.robot_model_file.c_str(),
                config.deployment.c_str());
    return 0;
  }

  RunOptions options;
  options.duration_s = duration.value_or(config.duration_s);
  options.log_dir = log_dir;
  options.summary_json = summary_file;
  options.progress = !quiet;
  try {
    const RunResult result = run(config, deployments, options);
    std::cout << to_text(result.summary);
    if (!summary_file.empty()) {
      std::ofstream out(summary_file);
      out << to_json(result.summary);
      if (!out) {
        std::fprintf(stderr, "juggler: cannot write %s\n", summary_file.c_str());
        return kExitFault;
      }
    }
    return result.exit_status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler: %s\n", e.what());
    return kExitFault;
  }
}

}  // namespace juggler::app
