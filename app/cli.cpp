// The `juggler` command line: parses it, loads and validates the config, runs the deployment it
// names, reports.
#include "cli.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "juggler/episodes/campaign.hpp"
#include "juggler/posture/main.hpp"
#include "juggler/replay/replay.hpp"
#include "juggler/tune/tune.hpp"
#include "run.hpp"

namespace juggler::app {

int juggler_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  using Subcommand = int (*)(int, char**, const cfg::DeploymentRegistry&);
  for (const auto& [name, subcommand] :
       {std::pair<std::string, Subcommand>{"campaign", episodes::campaign_main},
        {"tune", tune::tune_main},
        {"posture", posture::posture_main}}) {
    if (argc <= 1 || argv[1] != name) continue;
    try {
      return subcommand(argc - 1, argv + 1, deployments);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler %s: %s\n", name.c_str(), e.what());
      return common::kExitFault;
    }
  }
  CLI::App cli{"juggler: KUKA LBR iiwa paddle-juggling controller (see README.md)"};
  // campaign, tune and posture are dispatched above, before this parser: named here so --help shows
  // them.
  cli.footer(
      "Subcommands (each with its own --help):\n"
      "  juggler replay DIR          rewrite DIR/replay.html from a --log directory\n"
      "  juggler campaign FILE       run a campaign of episodes (cfg/campaigns/*.yaml)\n"
      "  juggler tune FILE           tune the law's gains with CMA-ES (cfg/tune/*.yaml)\n"
      "  juggler posture --config F  the posture with the most stroke acceleration");
  std::string config_file, check_file, summary_file, log_dir, data_dir;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  bool quiet = false;
  auto* config_opt = cli.add_option("--config", config_file, "config file (YAML)");
  auto* check_opt = cli.add_option("--check-config", check_file, "validate a config file and exit");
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
  std::optional<std::string> run_mode;
  cli.add_option("--mode", run_mode,
                 "juggle | hold | home: the run (over control.mode; default juggle; README)")
      ->check(CLI::Validator(
          [](const std::string& text) -> std::string {
            for (const char* name : cfg::kRunModeNames) {
              if (text == name) return {};
            }
            return "expected one of juggle, hold, home, got " + text;
          },
          "MODE"));
  common::add_seed_option(cli, seed);
  common::add_set_option(cli, overrides);
  common::add_summary_option(cli, summary_file);
  cli.add_option("--log", log_dir, "write CSV telemetry and a PNG plot into this directory");
  cli.add_option("--data-dir", data_dir,
                 "data directory (robot models ...); default $JUGGLER_DATA_DIR, else "
                 "<bindir>/../share/juggler");
  common::add_quiet_flag(cli, quiet);
  config_opt->excludes(check_opt);
  std::string replay_dir, replay_config;
  CLI::App* replay = cli.add_subcommand(
      "replay", "rewrite DIR/replay.html from DIR/telemetry.csv and DIR/run.json");
  replay->add_option("DIR", replay_dir, "a directory written by --log")->required();
  replay->add_option("--config", replay_config,
                     "take the robot and the axis from this config "
                     "instead of DIR/run.json");
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler", [&] {
        if (config_file.empty() && check_file.empty() && !replay->parsed()) {
          throw CLI::RequiredError("--config or --check-config");
        }
      })) {
    return *status;
  }

  if (replay->parsed()) return replay::replay_command(replay_dir, replay_config, deployments);

  cfg::Config config;
  if (const auto status = common::load_or_usage_error([&] {
        std::vector<std::string> all = overrides;
        if (seed) all.push_back("seed=" + std::to_string(*seed));
        if (run_mode) all.push_back("control.mode=" + *run_mode);
        cfg::LoadOptions load;
        load.data_dir = data_dir;
        config =
            cfg::load_config(check_file.empty() ? config_file : check_file, all, deployments, load);
      })) {
    return *status;
  }
  if (!check_file.empty()) {
    if (const cfg::DeploymentEntry* e = deployments.find(config.deployment);
        e && e->machine_warnings) {
      for (const std::string& w : e->machine_warnings(config)) {
        std::fprintf(stderr, "juggler: warning: %s\n", w.c_str());
      }
    }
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
    if (!summary_file.empty() &&
        !common::write_file_or_report(summary_file, to_json(result.summary), "juggler")) {
      return common::kExitFault;
    }
    return result.exit_status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler: %s\n", e.what());
    return common::kExitFault;
  }
}

}  // namespace juggler::app
