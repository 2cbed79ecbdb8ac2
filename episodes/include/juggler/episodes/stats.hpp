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

/// The Markdown summary of a complete campaign.
[[nodiscard]] std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                              const std::vector<EpisodeResult>& rows);

}  // namespace juggler::episodes
