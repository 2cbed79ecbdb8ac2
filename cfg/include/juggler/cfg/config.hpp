#pragma once
// The validated configuration of one `juggler` run. Start-up only: loading allocates and throws.
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/core/executive.hpp"
#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::cfg {

/// A config that cannot be used. `what()` is one line for the operator:
/// `FILE:LINE: KEY: expected ..., got ...` (LINE is 1-based; 0 when the key is missing).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Exit status for a usage or config error (BSD sysexits EX_USAGE).
inline constexpr int kExitUsage = 64;

struct Config {
  std::string file;                ///< the config file as given
  std::string deployment = "sim";  ///< only `sim` exists so far
  std::string robot_model;         ///< `robot.model` as written (name or path)
  std::string robot_model_file;    ///< the model file it resolved to
  core::RobotModel robot;
  double control_period_s = 0.001;
  double duration_s = 60.0;        ///< `control.duration_s`; `--duration` overrides
  core::LawParams law;
  core::IkParams ik;
  core::EstimatorParams estimator;
  core::SupervisorParams supervisor;
  sim::Scenario scenario;          ///< ball, camera, plant, seed
};

/// The control core's share of a config.
[[nodiscard]] inline core::ExecutiveParams executive_params(const Config& c) {
  return {c.law, c.ik, c.estimator, c.supervisor};
}

/// Loads `path`, applies each `key.path=value` override (value parsed as YAML), validates
/// everything and resolves the robot model. Throws ConfigError.
[[nodiscard]] Config load_config(const std::string& path,
                                 const std::vector<std::string>& overrides = {});

/// Reads a robot model file (cfg/robots/*.yaml). Throws ConfigError.
[[nodiscard]] core::RobotModel load_robot_model(const std::string& model_file);

/// Directory of the shipped configs, baked in at build time (the source tree's cfg/).
[[nodiscard]] std::string default_config_dir();

}  // namespace juggler::cfg
