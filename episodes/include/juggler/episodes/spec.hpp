#pragma once
// A campaign file (cfg/campaigns/*.yaml), read strictly: what `juggler campaign` and `juggler tune`
// draw their episodes from (README "Campaigns").
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"

namespace juggler::episodes {

/// A closed interval a parameter is drawn from, uniformly; lo == hi is a fixed value.
struct DrawRange {
  bool set = false;  ///< false: the parameter keeps the base config's value
  double lo = 0.0;
  double hi = 0.0;
};

/// A real ball: the campaign draws one of a list.
struct BallKind {
  std::string name;
  double mass_kg = 0.0;
  double radius_m = 0.0;
};

/// A campaign file, read strictly (unknown keys, wrong types and ranges fail with FILE:LINE).
struct CampaignSpec {
  std::string file;         ///< the campaign file as given
  std::string name;         ///< `name`
  std::string config_file;  ///< `config`, resolved against the campaign file's directory
  std::uint64_t episodes = 0;
  std::uint64_t seed = 0;
  double duration_s = 60.0;
  /// `set`: config overrides (`KEY=VALUE`, as `--set`) applied to every episode. None names a
  /// key the draws write (nor a section holding one, nor one inside one, nor `seed`):
  /// load_campaign refuses it, so a drawn value is never overridden, whatever the order.
  std::vector<std::string> sets;
  /// Where each of `sets` was written in the campaign file (an error in one names its line).
  std::vector<cfg::Origin> set_origins;
  /// `draw.start_center_m`: the xy point the start radius is drawn around (default: the law's
  /// axis).
  bool has_start_center = false;
  double start_center_x_m = 0.0;
  double start_center_y_m = 0.0;
  DrawRange
      start_radius_m;  ///< horizontal distance from the start centre (uniform over the annulus)
  DrawRange start_height_m;      ///< start height (base frame z)
  DrawRange start_speed_xy_mps;  ///< horizontal start speed, in a uniformly drawn direction
  DrawRange start_velocity_z_mps;
  std::vector<BallKind> balls;  ///< empty: the config's ball
  DrawRange restitution;
  DrawRange drag_coefficient;
  DrawRange camera_rate_hz;
  DrawRange camera_latency_s;
  DrawRange camera_noise_m;
  DrawRange camera_dropout_probability;
  std::vector<std::string> robots;  ///< empty: the config's robot
};

/// Reads a campaign file. Throws cfg::ConfigError (`FILE:LINE: KEY: expected ..., got ...`),
/// also for a `set:` entry that names a drawn key (`FILE:LINE: set[I]: expected a key the
/// episodes do not draw, got KEY=VALUE (draw: sets KEY per episode; drop one of the two)`).
[[nodiscard]] CampaignSpec load_campaign(const std::string& file);

}  // namespace juggler::episodes
