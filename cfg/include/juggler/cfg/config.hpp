#pragma once
// The validated configuration of one `juggler` run. Start-up only: loading allocates and throws.
//
// juggler_cfg reads the part every deployment shares (deployment, seed, robot, control, law, ik,
// estimator, supervisor). Each backend owns one top-level section named after its deployment
// (`sim:`, `hil:`, `lab:`) and registers a reader for it and a factory (`DeploymentEntry`);
// juggler_cfg knows no backend.
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "juggler/cfg/tree.hpp"
#include "juggler/core/executive.hpp"
#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/hal/deployment.hpp"

namespace juggler::cfg {

/// A backend's validated section. Each backend derives its own settings type from it.
class BackendSettings {
 public:
  virtual ~BackendSettings() = default;
};

/// `realtime:` how the loop thread runs outside simulated time (after libfranka's
/// enforce/ignore). In `sim` it is ignored: the loop is an ordinary thread running as fast as it
/// can.
struct RealtimeSettings {
  enum class Mode : std::uint8_t {
    kOff,     ///< an ordinary thread (the default)
    kTry,     ///< apply what the machine allows, warn about the rest
    kEnforce  ///< every setting or no run (exit 2)
  };
  Mode mode = Mode::kOff;
  int priority = 90;        ///< SCHED_FIFO priority of the loop thread, [1, 99]
  int cpu = -1;             ///< pin the loop thread to this CPU; -1: no pinning
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) and a pre-faulted stack
};

/// Reads a `realtime:` section into `out` (both programs' configs have one). Throws ConfigError.
void read_realtime(Map& m, RealtimeSettings& out);

/// `recorder:` the flight recorder: the loop's last cycles, dumped to a CSV file on a fault, on
/// STOP and on SIGUSR1 (README, "The flight recorder").
struct RecorderSettings {
  int cycles = 2000;  ///< cycles kept, [1, 20000]
  std::string dir;    ///< where dumps go; empty: the `--log` directory (neither: no recorder)
};

struct Config {
  std::string file;                ///< the config file as given
  std::string deployment = "sim";  ///< `deployment:`, one of the registered deployments
  Origin deployment_origin;        ///< where `deployment:` was written
  std::string data_dir;            ///< the data directory used ("" when none was found)
  std::string robot_model;         ///< `robot.model` as written (name or path)
  std::string robot_model_file;    ///< the model file it resolved to
  core::RobotModel robot;
  std::uint64_t seed = 1;    ///< `seed`: seeds whatever the backend randomises
  double duration_s = 60.0;  ///< `control.duration_s`; `--duration` overrides
  core::LawParams law;
  core::IkParams ik;
  core::EstimatorParams estimator;
  core::SupervisorParams supervisor;
  /// `control.mode` (juggle, hold, home; `juggler --mode` overrides), `control.speed_override`
  /// (resolved: 0.1 for home, 1 otherwise, unless written) and home's keys.
  core::ModeParams mode;
  RealtimeSettings realtime;
  RecorderSettings recorder;
  /// The deployment's section as its backend read it (never null after load_config).
  std::shared_ptr<const BackendSettings> backend;
};

/// One deployment a backend provides.
struct DeploymentEntry {
  std::string name;  ///< the `deployment:` value and the key of its section
  /// Reads and validates the backend's section. `section` is the map at key `name` (absent: an
  /// empty map, so its required keys are reported missing); `common` is everything else, already
  /// read. Start-up only; throws ConfigError. Reads nothing but config files.
  std::function<std::shared_ptr<const BackendSettings>(Map& section, const Config& common)> read;
  /// Builds the deployment from a config whose `backend` this entry's `read` returned. Allocates;
  /// opens no connection (that is `configure`). Throws std::runtime_error. May be empty in a
  /// program that only validates configs.
  std::function<std::unique_ptr<hal::Deployment>(const Config& config)> make;
  /// What `--check-config` warns of on this machine without failing: what `configure` would
  /// fail on here but may hold where the config runs (a network interface this machine lacks).
  /// One line each; may be empty.
  std::function<std::vector<std::string>(const Config& config)> machine_warnings;
};

/// The deployments a program can run: a map from `deployment:` name to entry.
class DeploymentRegistry {
 public:
  /// Adds `entry`. Throws std::invalid_argument for an empty or repeated name or a missing reader.
  void add(DeploymentEntry entry);
  /// The entry called `name`, or nullptr.
  [[nodiscard]] const DeploymentEntry* find(const std::string& name) const;
  /// Registered names, sorted.
  [[nodiscard]] std::vector<std::string> names() const;

 private:
  std::map<std::string, DeploymentEntry> entries_;
};

/// The section settings of `config` as the backend's type. Throws std::logic_error if the config
/// was read by another backend.
template <class Settings>
[[nodiscard]] const Settings& backend_settings(const Config& config) {
  const auto* s = dynamic_cast<const Settings*>(config.backend.get());
  if (s == nullptr) throw std::logic_error("config section read by another backend");
  return *s;
}

/// The control core's share of a config. The period is not in it: it is the arm's
/// (`hal::Arm::period()`), which the executive reads.
[[nodiscard]] inline core::ExecutiveParams executive_params(const Config& c) {
  return {c.law, c.ik, c.estimator, c.supervisor, c.mode};
}

struct LoadOptions {
  /// The data directory (robot model files and other shipped data); "" resolves it with
  /// `resolve_data_dir("")`.
  std::string data_dir;
};

/// Loads `path`, applies each `key.path=value` override (value parsed as YAML), validates the
/// common part, resolves the robot model, picks the deployment from `deployments` (an unknown
/// one is a ConfigError at the `deployment:` key) and has its backend read its section. Throws
/// ConfigError.
[[nodiscard]] Config load_config(const std::string& path, const std::vector<std::string>& overrides,
                                 const DeploymentRegistry& deployments,
                                 const LoadOptions& options = {});

/// The `control.mode` names, in the order errors list them, and the name of `mode`.
inline constexpr const char* kRunModeNames[] = {"juggle", "hold", "home"};
[[nodiscard]] const char* to_string(core::RunMode mode) noexcept;
/// `control.speed_override` when the config does not set it: 0.1 for `home`, else 1.
[[nodiscard]] double default_speed_override(core::RunMode mode) noexcept;

/// Reads a robot model file (cfg/robots/*.yaml). Throws ConfigError.
[[nodiscard]] core::RobotModel load_robot_model(const std::string& model_file);

// ---- Data files -------------------------------------------------------------------------------
// Robot model files and other data ship in a data directory, found at run time (never through a
// path baked in at build time), first of:
//   1. the configured directory (`--data-dir DIR`), which must exist;
//   2. $JUGGLER_DATA_DIR, when set and not empty, which must exist;
//   3. <directory of the running executable>/../share/juggler, when it exists. An installed
//      `bin/juggler` finds `share/juggler/`; in a build tree, CMake copies cfg/'s data to
//      build/<preset>/share/juggler/ beside build/<preset>/bin/.
// None found: "" (bare robot names then resolve only next to the config file).

/// Environment variable naming the data directory.
inline constexpr const char* kDataDirEnv = "JUGGLER_DATA_DIR";

/// The directory of the running executable (from /proc/self/exe), "" if unknown.
[[nodiscard]] std::string executable_dir();

/// The binary-relative data directory for an executable in `exe_dir`: `exe_dir/../share/juggler`,
/// normalised (whether or not it exists).
[[nodiscard]] std::string data_dir_beside(const std::string& exe_dir);

/// Applies the rule above. `configured` is `--data-dir` ("" when not given). Throws ConfigError
/// (`--data-dir:0: data_dir: ...` or `$JUGGLER_DATA_DIR:0: ...`) for a configured directory that
/// does not exist.
[[nodiscard]] std::string resolve_data_dir(const std::string& configured);

}  // namespace juggler::cfg
