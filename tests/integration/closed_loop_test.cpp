// Closed-loop juggling in simulation, 60 s of simulated time each: the real Simbody plant, the
// camera model and the control core, exactly as `juggler --config cfg/sim.yaml` runs them.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/core/alloc_guard.hpp"
#include "deployments.hpp"
#include "run.hpp"

namespace juggler::app {
namespace {

struct Case {
  const char* name;
  const char* config;  // relative to the source tree
  std::vector<std::string> overrides;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class ClosedLoop : public ::testing::TestWithParam<Case> {};

TEST_P(ClosedLoop, JugglesSixtySecondsInsideTheLimits) {
  const Case& c = GetParam();
  const cfg::DeploymentRegistry deployments = standard_deployments();
  const cfg::Config config =
      cfg::load_config(std::string(JUGGLER_SOURCE_DIR "/") + c.config, c.overrides, deployments);
  RunOptions options;
  options.duration_s = 60.0;
  options.progress = false;
  const RunResult r = run(config, deployments, options);
  const Summary& s = r.summary;
  std::printf("%s", to_text(s).c_str());
  RecordProperty("hits", static_cast<int>(s.hits));
  RecordProperty("lateral_rms_mm", static_cast<int>(s.lateral_rms_m * 1000.0));
  EXPECT_FALSE(s.dropped) << "dropped at " << s.time_to_drop_s << " s";
  EXPECT_NEAR(s.sim_time_s, 60.0, 0.01);
  EXPECT_EQ(s.limit_violations, 0u);  // the command-stream monitor's count
  EXPECT_GE(s.extra.at("monitor_checked"), 59'000.0);  // ... over every command sent
  // Counted over whole cycles (await_state to record); the plant's own are apart and many.
  EXPECT_EQ(s.rt_heap_allocations, 0u);
  EXPECT_GT(s.plant_heap_allocations, 1000u);
  EXPECT_TRUE(core::alloc::hooked() && core::alloc::self_test());  // the 0 above is not vacuous
  EXPECT_LE(s.lateral_rms_m, 0.05);
  EXPECT_GT(s.lateral_samples, 50u);  // it really juggled after the first 10 s
  EXPECT_GT(s.apex_samples, 50u);
  EXPECT_EQ(r.exit_status, kExitOk);
  for (const auto& [kind, n] : s.faults) EXPECT_EQ(n, 0u) << kind;
}

std::vector<std::string> start(const char* xyz) {
  return {std::string("sim.ball.start_position=") + xyz};
}

INSTANTIATE_TEST_SUITE_P(
    DefaultScenario, ClosedLoop,
    ::testing::Values(Case{"centre", "cfg/sim.yaml", start("[0.88, 0.0, 1.0]")},
                      Case{"paper_start", "cfg/sim.yaml", start("[1.05, 0.15, 1.0]")},
                      Case{"near_left_high", "cfg/sim.yaml", start("[0.70, -0.20, 1.2]")},
                      Case{"far_right_low", "cfg/sim.yaml", start("[1.10, -0.25, 0.9]")},
                      Case{"centre_left", "cfg/sim.yaml", start("[0.88, 0.30, 1.1]")},
                      Case{"iiwa14_centre", "cfg/sim.yaml",
                           {"robot.model=iiwa14", "sim.ball.start_position=[0.88, 0.0, 1.0]"}},
                      Case{"paper_scenario", "cfg/scenarios/paper.yaml", {}}),
    [](const ::testing::TestParamInfo<Case>& p) { return std::string(p.param.name); });

TEST(ClosedLoopDeterminism, SameSeedSameRunOtherSeedOtherRun) {
  const std::string file = JUGGLER_SOURCE_DIR "/cfg/sim.yaml";
  RunOptions options;
  options.duration_s = 15.0;
  options.progress = false;
  const cfg::DeploymentRegistry d = standard_deployments();
  const Summary a = run(cfg::load_config(file, {"seed=3"}, d), d, options).summary;
  const Summary b = run(cfg::load_config(file, {"seed=3"}, d), d, options).summary;
  const Summary c = run(cfg::load_config(file, {"seed=4"}, d), d, options).summary;
  EXPECT_EQ(a.hits, b.hits);
  EXPECT_EQ(a.lateral_rms_m, b.lateral_rms_m);  // bit-identical
  EXPECT_EQ(a.apex_height_mean_m, b.apex_height_mean_m);
  EXPECT_EQ(a.max_joint_velocity_ratio, b.max_joint_velocity_ratio);
  EXPECT_NE(a.lateral_rms_m, c.lateral_rms_m);  // the seed drives the camera noise
}

}  // namespace
}  // namespace juggler::app
