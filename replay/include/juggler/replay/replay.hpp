#pragma once
// The 3D replay of a run: DIR/replay.html, one self-contained page (three.js inlined, the robot's
// kinematic chain and the decimated telemetry embedded as JSON) that opens from disk offline.
// Start-up / shutdown code: allocates and throws.
#include <Eigen/Core>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "juggler/cfg/config.hpp"
#include "juggler/core/robot_model.hpp"

namespace juggler::replay {

/// What the page needs besides the telemetry. Kept in DIR/run.json so that `juggler replay DIR`
/// rebuilds the page without the config or the model file (either may have changed since).
struct ReplayScene {
  std::string config_file;       ///< informational
  std::string robot_model_file;  ///< informational; the chain below is what the page uses
  core::RobotModel robot;        ///< chain, paddle mount and home pose (limits, inertias unused)
  Eigen::Vector2d center_m{0.0, 0.0};  ///< the juggling axis (law.center), base frame (m)
  double paddle_home_z_m = 0.0;        ///< paddle centre height at the home pose (m)
  double apex_target_z_m = 0.0;        ///< the ball centre's target apex height (m)
  double ball_radius_m = 0.02;
  double control_period_s = 0.001;
};

/// One line for the operator: what could not be read or written.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The scene of a run with `config` (the paddle's home height from the model's kinematics).
[[nodiscard]] ReplayScene replay_scene(const cfg::Config& config, double period_s);

struct ReplayStats {
  std::string page;           ///< path written
  std::uint64_t rows = 0;     ///< telemetry rows read
  std::uint64_t frames = 0;   ///< frames embedded
  std::uint64_t impacts = 0;  ///< impacts (each one a frame, at its exact cycle)
  std::uint64_t observations = 0;
  std::uint64_t bytes = 0;    ///< size of the page
  bool ground_truth = false;  ///< the telemetry had the true ball position
};

/// The three.js build inlined into the page: $JUGGLER_THREE_JS if set, else Debian's libjs-three.
[[nodiscard]] std::string three_js_path();

/// Writes DIR/run.json from `scene`, then DIR/replay.html from DIR/telemetry.csv. Throws
/// ReplayError (run.json is written first, so a failed page can be rebuilt with `juggler replay`).
ReplayStats write_replay(const std::string& dir, const ReplayScene& scene);

/// What `juggler --log DIR` calls once DIR/telemetry.csv is closed: write_replay with the scene
/// of `config`, one line on stderr either way. False when the page could not be written.
[[nodiscard]] bool write_replay(const std::string& dir, const cfg::Config& config,
                                double period_s) noexcept;

/// `juggler replay DIR [--config FILE]`: rewrites DIR/replay.html from DIR/telemetry.csv and
/// DIR/run.json, or from `config_file` when given (then run.json is rewritten too). Returns the
/// exit status: 0 written, 2 not (one line on stderr), 64 a bad config.
[[nodiscard]] int replay_command(const std::string& dir, const std::string& config_file,
                                 const cfg::DeploymentRegistry& deployments);

/// Reads the scene back from DIR/run.json. Throws ReplayError.
[[nodiscard]] ReplayScene read_run_json(const std::string& dir);

/// DIR/replay.html from DIR/telemetry.csv and `scene`, without touching run.json. Throws
/// ReplayError.
ReplayStats write_replay_page(const std::string& dir, const ReplayScene& scene);

}  // namespace juggler::replay
