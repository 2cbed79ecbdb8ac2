#pragma once
// One finished episode and the campaign's table of them (episodes.csv): written, read back, and
// read from an episode's summary JSON.
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/episodes/draws.hpp"

namespace juggler::episodes {

/// One finished episode, as its table row holds it.
struct EpisodeResult {
  Episode episode;
  int exit_status = 0;
  bool success = false;    ///< exit 0 and still juggling at the end
  std::string end_reason;  ///< none, dropped, carried, stalled, fault, error
  double sim_time_s = 0.0;
  double time_to_end_s = 0.0;  ///< the episode's duration when it did not end
  std::uint64_t hits = 0;
  double lateral_rms_m = 0.0;
  double apex_mean_m = 0.0;
  double apex_error_m = 0.0;  ///< |apex mean - law.apex_height_m|
  double apex_std_m = 0.0;    ///< spread of the apexes (not in the table; `juggler tune` uses it)
  /// The estimator's online restitution at the end, relative to the paddle: the ball's and the
  /// arm's give together (NaN when fewer than 3 bounces were measured). docs/results.md relates
  /// it to what the arm's acceleration limits can sustain.
  double restitution_estimate = 0.0;
  std::string command;  ///< the replay command line
};

/// The CSV table of `rows` (sorted by episode), deterministic: no wall time.
[[nodiscard]] std::string episodes_csv(const std::vector<EpisodeResult>& rows);
/// Parses a table written by episodes_csv. Throws std::runtime_error naming FILE:LINE.
[[nodiscard]] std::vector<EpisodeResult> parse_episodes_csv(const std::string& text,
                                                            const std::string& file);

/// An episode's result from the summary JSON it wrote (`juggler --summary`, read with
/// summary_from_json); a missing or unreadable summary reads as end_reason `error`. `target_apex_m`
/// the law's apex target (for the apex error).
[[nodiscard]] EpisodeResult read_episode_result(const Episode& e, int exit_status,
                                                const std::string& summary_file,
                                                double target_apex_m);

}  // namespace juggler::episodes
