// juggler-emulator: plays the robot side for `deployment: hil` -- a Sunrise controller running an
// FRI joint-position overlay over a Simbody plant stepped in real time, and the ball tracker over
// DDS -- with seeded fault injection. See README.md ("Hardware in the loop").
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "emulator/emulator.hpp"
#include "emulator/emulator_config.hpp"
#include "juggler/cfg/config.hpp"

int main(int argc, char** argv) {
  using namespace juggler;
  CLI::App cli{"juggler-emulator: the robot (FRI) and ball tracker (DDS) for hil runs"};
  std::string config_file, summary_file, data_dir;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  bool quiet = false, check = false;
  cli.add_option("--config", config_file, "config file (YAML), e.g. cfg/emulator.yaml")->required();
  cli.add_option("--set", overrides, "override a config key: key.path=value (value is YAML)")
      ->allow_extra_args(false);
  cli.add_option("--duration", duration, "seconds to run (default run.duration_s; 0: until stopped)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--seed", seed, "random seed (overrides `seed`)");
  cli.add_option("--summary", summary_file, "write the run summary as JSON to this file");
  cli.add_option("--data-dir", data_dir, "directory of the shipped data (robots/, dds/)");
  cli.add_flag("--check-config", check, "validate the config and exit");
  cli.add_flag("--quiet", quiet, "no session events on stderr");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    std::fprintf(stderr, "juggler-emulator: %s (try --help)\n", e.what());
    return cfg::kExitUsage;
  }

  emu::EmulatorConfig config;
  try {
    if (seed) overrides.push_back("seed=" + std::to_string(*seed));
    config = emu::load_emulator_config(config_file, overrides, cfg::resolve_data_dir(data_dir));
  } catch (const cfg::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cfg::kExitUsage;
  }
  if (check) {
    std::printf("%s: ok (robot %s from %s, FRI %s:%u -> %s:%u every %u ms)\n", config_file.c_str(),
                config.robot.name.c_str(), config.robot_model_file.c_str(),
                config.fri.local_address.c_str(), config.fri.local_port,
                config.fri.client_address.c_str(), config.fri.client_port, config.fri.send_period_ms);
    return 0;
  }

  emu::EmulatorOptions options;
  options.duration_s = duration.value_or(config.duration_s);
  options.quiet = quiet;
  try {
    const emu::EmulatorSummary summary = emu::run_emulator(config, options);
    std::cout << emu::to_text(summary) << std::flush;
    if (!summary_file.empty()) {
      std::ofstream out(summary_file);
      out << emu::to_json(summary);
      if (!out) {
        std::fprintf(stderr, "juggler-emulator: cannot write %s\n", summary_file.c_str());
        return emu::kEmuFailure;
      }
    }
    if (summary.illegal_axis_delta > 0) {
      std::fprintf(stderr, "juggler-emulator: the illegal-axis-delta safety stop fired %llu times\n",
                   static_cast<unsigned long long>(summary.illegal_axis_delta));
      return emu::kEmuSafetyStop;
    }
    return emu::kEmuOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-emulator: %s\n", e.what());
    return emu::kEmuFailure;
  }
}
