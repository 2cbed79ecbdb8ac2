// `juggler tune`'s pieces that need no episode: the objective's formula (docs/tuning.md) and the
// tuned gains written as a nested config fragment.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "juggler/tune/tune.hpp"

namespace juggler::app {
namespace {

episodes::EpisodeResult juggled(double lateral_m, double apex_mean_m, double apex_std_m) {
  episodes::EpisodeResult r;
  r.success = true;
  r.end_reason = "none";
  r.time_to_end_s = 20.0;
  r.lateral_rms_m = lateral_m;
  r.apex_mean_m = apex_mean_m;
  r.apex_std_m = apex_std_m;
  return r;
}

TEST(TuneObjective, AddsSurvivalAxisAndApexTermsWithTheirWeights) {
  const tune::TuneObjective o{.survival = 1.0, .axis = 0.5, .apex = 0.25, .axis_scale_m = 0.05};
  // Juggled to the end, 1 cm off the axis, apex 0.45 m (std 0.02) for 0.5 m.
  EXPECT_NEAR(tune::episode_cost(juggled(0.01, 0.45, 0.02), 20.0, 0.5, o),
              0.5 * 0.2 + 0.25 * 0.07 / 0.5, 1e-12);
  // Perfect: no cost.
  EXPECT_NEAR(tune::episode_cost(juggled(0.0, 0.5, 0.0), 20.0, 0.5, o), 0.0, 1e-12);
  // Dropped after 5 of 20 s before any figure: survival 0.75, the missing figures count as 1.
  episodes::EpisodeResult drop;
  drop.end_reason = "dropped";
  drop.time_to_end_s = 5.0;
  drop.lateral_rms_m = std::nan("");
  drop.apex_mean_m = std::nan("");
  drop.apex_std_m = std::nan("");
  EXPECT_NEAR(tune::episode_cost(drop, 20.0, 0.5, o), 0.75 + 0.5 + 0.25, 1e-12);
  // Far off the axis and a wild apex saturate at 1 each.
  EXPECT_NEAR(tune::episode_cost(juggled(0.3, 1.5, 0.4), 20.0, 0.5, o), 0.5 + 0.25, 1e-12);
  // An episode that wrote no summary counts as not survived at all.
  episodes::EpisodeResult error = drop;
  error.end_reason = "error";
  error.time_to_end_s = std::nan("");
  EXPECT_NEAR(tune::episode_cost(error, 20.0, 0.5, o), 1.0 + 0.5 + 0.25, 1e-12);
}

TEST(TuneFragment, NestsTheKeysUnderTheirSectionsAfterTheBase) {
  const std::string text = tune::gains_fragment(
      "# header\n", "../../cfg/sim.yaml",
      {{"law.Kp", "4.2"}, {"estimator.restitution", "0.8"}, {"law.Kv", "1.1"}});
  EXPECT_EQ(text,
            "# header\nbase: ../../cfg/sim.yaml\nlaw:\n  Kp: 4.2\n  Kv: 1.1\nestimator:\n  "
            "restitution: 0.8\n");
}

}  // namespace
}  // namespace juggler::app
