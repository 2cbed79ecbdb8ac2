#pragma once
// `juggler tune`: tunes the law's gains with CMA-ES (cmaes.hpp) over the episodes of a campaign,
// the objective of the paper's section IV-C (survival time, distance from the axis) plus apex
// regularity, then validates the start and the tuned gains on held-out episodes on the full
// plant (README "Tuning", docs/tuning.md "Automatic tuning"). The episodes run as child
// processes of `juggler`, as the campaign's do (campaign.hpp's episodes::run_jobs).
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/episodes/spec.hpp"
#include "juggler/episodes/table.hpp"

namespace juggler::tune {

/// One gain to tune: a numeric config key, its bounds and its start.
struct TuneGain {
  std::string key;  ///< full config key (`Kp` in the file means `law.Kp`)
  double lo = 0.0;
  double hi = 0.0;
  double start = 0.0;
  bool log_scale = false;  ///< search log(value) (bounds must be > 0)
};

/// A set of episodes of the campaign: indices [first, first + episodes), each run for duration_s
/// with `sets` (key=value) applied after the draws.
struct TuneEpisodes {
  std::uint64_t first = 0;
  std::uint64_t episodes = 0;
  double duration_s = 0.0;
  std::vector<std::string> sets;
};

/// Weights of the objective (docs/tuning.md): per episode
///   J_e = survival * (1 - t_end / T) + axis * min(1, lateral_rms / axis_scale_m)
///         + apex * min(1, (|apex_mean - target| + apex_std) / target)
/// with a missing figure (no hits after the settle time) counted as 1; J = mean of J_e.
struct TuneObjective {
  double survival = 1.0;
  double axis = 0.25;
  double apex = 0.25;
  double axis_scale_m = 0.05;
};

/// A tune file (cfg/tune/*.yaml), read strictly: unknown keys, bad ranges, an unknown gain,
/// inverted bounds and overlapping episode sets fail with FILE:LINE.
struct TuneSpec {
  std::string file;
  std::string name;
  episodes::CampaignSpec
      campaign;            ///< the draws (its episodes, seed, duration_s are not used: see below)
  std::uint64_t seed = 1;  ///< CMA-ES's
  TuneEpisodes train;
  TuneEpisodes validate;  ///< held out: their seeds are disjoint from train's
  std::vector<TuneGain> gains;
  int population = 0;  ///< 0: CMA-ES's default for the dimension
  int generations = 10;
  double sigma0 = 0.3;  ///< initial step, as a fraction of each gain's range
  TuneObjective objective;
};

/// Reads a tune file; `deployments` checks every gain against the campaign's config.
/// Throws cfg::ConfigError (`FILE:LINE: KEY: ...`).
[[nodiscard]] TuneSpec load_tune(const std::string& file,
                                 const cfg::DeploymentRegistry& deployments,
                                 const std::string& data_dir);

/// J_e above for one episode run for `duration_s` against the apex target `target_apex_m`.
[[nodiscard]] double episode_cost(const episodes::EpisodeResult& r, double duration_s,
                                  double target_apex_m, const TuneObjective& objective);

/// Gains as a YAML fragment: `base: BASE` then the keys nested (law: Kp: ...), values as given.
[[nodiscard]] std::string gains_fragment(
    const std::string& header, const std::string& base,
    const std::vector<std::pair<std::string, std::string>>& values);

/// `juggler tune ...` (argv[0] is "tune"). Returns the exit status.
int tune_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::tune
