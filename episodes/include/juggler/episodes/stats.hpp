#pragma once
// The statistics of a campaign's table: the success rate's interval, percentiles, the Markdown
// summary (summary.md).
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/episodes/table.hpp"

namespace juggler::episodes {

/// The Wilson score interval for k successes in n trials at z (1.96: 95 %).
void wilson_interval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi);

/// Nearest-rank percentile of sorted `v` (deterministic; p in [0, 1]); NaN when `v` is empty.
[[nodiscard]] double percentile_sorted(const std::vector<double>& v, double p);

/// The paddle's reach from the base axis at its home height (core::PaddleReach of the campaign's
/// robot model): the bands the summary splits the starts into.
struct ReachBands {
  double centre_m = 0.0;  ///< the paddle centre's reach (m); 0: unknown, no split
  double rim_m = 0.0;     ///< the rim's (m)
};

/// The horizontal distance from the base axis of an episode's drawn start
/// (`sim.ball.start_position`); NaN when the episode draws none.
[[nodiscard]] double start_distance_m(const Episode& e);

/// The Markdown summary of a complete campaign. Episodes refused as `unreachable` (their
/// landing beyond the rim's reach) are not counted as the law's failures: the headline rate is
/// over the others. With `reach` known and the starts drawn, the success by band of the start's
/// distance from the base axis: inside the centre's reach, between it and the rim's, beyond.
[[nodiscard]] std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                              const std::vector<EpisodeResult>& rows,
                                              const ReachBands& reach = {});

}  // namespace juggler::episodes
