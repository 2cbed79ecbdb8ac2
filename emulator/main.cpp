// juggler-emulator: plays the robot side for `deployment: hil` -- a Sunrise controller running an
// FRI joint-position overlay over a Simbody plant stepped in real time, and the ball tracker over
// DDS -- with seeded fault injection. See README.md ("Hardware in the loop").
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "emulator/emulator.hpp"
#include "emulator/emulator_config.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/common/cli.hpp"
#include "juggler/fri/send_period.hpp"

int main(int argc, char** argv) {
  using namespace juggler;
  CLI::App cli{"juggler-emulator: the robot (FRI) and ball tracker (DDS) for hil runs"};
  std::string config_file, summary_file, data_dir;
  std::optional<double> duration;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> overrides;
  std::string check_file;
  bool quiet = false;
  auto* config_opt =
      cli.add_option("--config", config_file, "config file (YAML), e.g. cfg/emulator.yaml");
  common::add_set_option(cli, overrides);
  cli.add_option("--duration", duration,
                 "seconds to run (default run.duration_s; 0: until stopped)")
      ->check(CLI::NonNegativeNumber);
  common::add_seed_option(cli, seed);
  common::add_summary_option(cli, summary_file);
  cli.add_option("--data-dir", data_dir, "directory of the shipped data (robots/, dds/)");
  // As juggler's: `--check-config FILE`; or, bare, the file --config names.
  auto* check_opt = cli.add_option("--check-config", check_file,
                                   "validate a config file (bare: --config's) and exit")
                        ->expected(0, 1);
  common::add_quiet_flag(cli, quiet, "no start-up line and no session events on stderr");
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler-emulator", [&] {
        if (config_opt->count() == 0 && check_file.empty()) {
          throw CLI::RequiredError("--config or --check-config FILE");
        }
        if (config_opt->count() > 0 && !check_file.empty() && check_file != config_file) {
          throw CLI::ValidationError("--check-config " + check_file,
                                     "names another file than --config " + config_file);
        }
      })) {
    return *status;
  }
  const bool check = check_opt->count() > 0;
  if (!check_file.empty()) config_file = check_file;

  emu::EmulatorConfig config;
  if (const auto status = common::load_or_usage_error([&] {
        if (seed) overrides.push_back("seed=" + std::to_string(*seed));
        config = emu::load_emulator_config(config_file, overrides, cfg::resolve_data_dir(data_dir));
      })) {
    return *status;
  }
  if (check) {
    const bool can = config.ball_transport == hil::BallTransport::kCan;
    const std::string warning =
        can ? hil::missing_interface_warning("can.interface", config.can.interface)
            : hil::missing_interface_warning("dds.interface", config.dds.network_interface);
    if (!warning.empty()) std::fprintf(stderr, "juggler-emulator: warning: %s\n", warning.c_str());
    std::printf("%s: ok (robot %s from %s, FRI %s:%u -> %s:%u every %u ms)\n", config_file.c_str(),
                config.robot.name.c_str(), config.robot_model_file.c_str(),
                config.fri.local_address.c_str(), config.fri.local_port,
                config.fri.client_address.c_str(), config.fri.client_port,
                fri::wire_period_ms(fri::send_period_ns(config.fri.send_period_s)));
    return 0;
  }

  emu::EmulatorOptions options;
  options.duration_s = duration.value_or(config.duration_s);
  options.quiet = quiet;
  if (!quiet) {
    // Where it serves and whom it expects, before the first period.
    std::string ball;
    if (config.ball_transport == hil::BallTransport::kCan) {
      ball = "over CAN on " + config.can.interface + " (tracker " +
             std::to_string(config.can.tracker_id) + ")";
    } else if (config.dds_enabled) {
      ball = "over DDS, topic " + config.dds.ball_topic + ", domain " +
             std::to_string(config.dds.domain_id) + " (tracker " +
             std::to_string(config.dds.tracker_id) + ")";
    } else {
      ball = "not published (dds.enabled false)";
    }
    char until[64] = "until SIGINT or SIGTERM";
    if (options.duration_s > 0.0)
      std::snprintf(until, sizeof until, "for %g s", options.duration_s);
    std::fprintf(stderr,
                 "juggler-emulator: FRI from %s:%u to the client at %s:%u every %u ms, plant %s "
                 "(%s), ball %s; %s\n",
                 config.fri.local_address.c_str(), config.fri.local_port,
                 config.fri.client_address.c_str(), config.fri.client_port,
                 fri::wire_period_ms(fri::send_period_ns(config.fri.send_period_s)),
                 sim::to_string(config.world.scenario.engine), config.robot.name.c_str(),
                 ball.c_str(), until);
  }
  try {
    const emu::EmulatorSummary summary = emu::run_emulator(config, options);
    std::cout << emu::to_text(summary) << std::flush;
    if (!summary_file.empty() &&
        !common::write_file_or_report(summary_file, emu::to_json(summary), "juggler-emulator")) {
      return common::kEmuFailure;
    }
    if (summary.illegal_axis_delta > 0) {
      std::fprintf(stderr,
                   "juggler-emulator: the illegal-axis-delta safety stop fired %llu times\n",
                   static_cast<unsigned long long>(summary.illegal_axis_delta));
      return common::kEmuSafetyStop;
    }
    return common::kEmuOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-emulator: %s\n", e.what());
    return common::kEmuFailure;
  }
}
