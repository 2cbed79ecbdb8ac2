// Closed-loop juggling in simulation, 60 s of simulated time each: the real plant, the camera
// model and the control core, exactly as `juggler --config cfg/sim.yaml` runs them, each case
// against both engines (`sim.engine`: Simbody, MuJoCo) with the same bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <vector>

#include "deployments.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/core/alloc_guard.hpp"
#include "run.hpp"

namespace juggler::app {
namespace {

constexpr const char* kEngines[] = {"simbody", "mujoco"};

/// `overrides` with the engine chosen.
std::vector<std::string> on(const char* engine, std::vector<std::string> overrides) {
  overrides.push_back(std::string("sim.engine=") + engine);
  return overrides;
}

bool is_mujoco(const char* engine) { return std::string(engine) == "mujoco"; }

struct Case {
  const char* name;
  const char* config;  // relative to the source tree
  std::vector<std::string> overrides;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class ClosedLoop : public ::testing::TestWithParam<std::tuple<Case, const char*>> {};

TEST_P(ClosedLoop, JugglesSixtySecondsInsideTheLimits) {
  const Case& c = std::get<0>(GetParam());
  const char* engine = std::get<1>(GetParam());
  const cfg::DeploymentRegistry deployments = standard_deployments();
  const cfg::Config config = cfg::load_config(std::string(JUGGLER_SOURCE_DIR "/") + c.config,
                                              on(engine, c.overrides), deployments);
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
  EXPECT_EQ(s.limit_violations, 0u);                   // the command-stream monitor's count
  EXPECT_GE(s.extra.at("monitor_checked"), 59'000.0);  // ... over every command sent
  // Counted over whole cycles (await_state to record). Simbody's own are apart and many; MuJoCo
  // is not exempt: the whole simulated cycle, plant included, allocates nothing.
  EXPECT_EQ(s.rt_heap_allocations, 0u);
  if (is_mujoco(engine)) {
    EXPECT_EQ(s.plant_heap_allocations, 0u);
    EXPECT_EQ(s.extra.at("sim_engine_mujoco"), 1.0);
  } else {
    EXPECT_GT(s.plant_heap_allocations, 1000u);
    EXPECT_EQ(s.extra.at("sim_engine_mujoco"), 0.0);
  }
  EXPECT_EQ(s.extra.at("sim_plant_faults"), 0.0);
  EXPECT_TRUE(core::alloc::hooked() && core::alloc::self_test());  // the 0 above is not vacuous
  EXPECT_LE(s.lateral_rms_m, 0.05);
  EXPECT_GT(s.lateral_samples, 50u);  // it really juggled after the first 10 s
  EXPECT_GT(s.apex_samples, 50u);
  EXPECT_EQ(r.exit_status, common::kExitOk);
  for (const auto& [kind, n] : s.faults) EXPECT_EQ(n, 0u) << kind;
}

std::vector<std::string> start(const char* xyz) {
  return {std::string("sim.ball.start_position=") + xyz};
}

// A ball released at `xyz` juggles (3 s, at least 4 hits) with the boolean config `key` on and
// drops with it off; never a limit violation.
void expect_met_only_with(const char* engine, const char* xyz, const std::string& key) {
  const cfg::DeploymentRegistry deployments = standard_deployments();
  RunOptions options;
  options.duration_s = 3.0;
  options.progress = false;
  for (const bool with : {true, false}) {
    std::vector<std::string> o = start(xyz);
    o.push_back(key + "=" + (with ? "true" : "false"));
    const Summary s =
        run(cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", on(engine, o), deployments),
            deployments, options)
            .summary;
    EXPECT_EQ(s.dropped, !with) << key << " " << with << ": " << to_text(s);
    if (with) {
      EXPECT_GE(s.hits, 4u);
    }
    EXPECT_EQ(s.limit_violations, 0u);
  }
}

// The case above needs the saturation step: without it the limiter scales every joint down for
// A2 and A3 at their acceleration limits and A6 at its band, and the paddle stops short.
class SaturationStep : public ::testing::TestWithParam<const char*> {};

TEST_P(SaturationStep, ABallFallingTowardTheBaseIsMetOnlyWithIt) {
  expect_met_only_with(GetParam(), "[0.48, -0.05, 1.0]", "ik.saturation");
}

INSTANTIATE_TEST_SUITE_P(BothEngines, SaturationStep, ::testing::ValuesIn(kEngines));

// 0.45 m toward the base, released 0.6 m above the paddle: from home's branch A6 reaches its band
// and A1/A4 their speed limits, and the paddle arrives 0.2 m short; leaning the nullspace to the
// model's intercept posture meets the ball (docs/tuning.md, `ik.intercept_posture`).
class InterceptPosture : public ::testing::TestWithParam<const char*> {};

TEST_P(InterceptPosture, ABallFarTowardTheBaseIsMetOnlyWithIt) {
  expect_met_only_with(GetParam(), "[0.43, -0.05, 0.95]", "ik.intercept_posture");
}

INSTANTIATE_TEST_SUITE_P(BothEngines, InterceptPosture, ::testing::ValuesIn(kEngines));

INSTANTIATE_TEST_SUITE_P(
    DefaultScenario, ClosedLoop,
    ::testing::Combine(
        ::testing::Values(Case{"centre", "cfg/sim.yaml", start("[0.88, 0.0, 1.0]")},
                          Case{"paper_start", "cfg/sim.yaml", start("[1.05, 0.15, 1.0]")},
                          Case{"near_left_high", "cfg/sim.yaml", start("[0.70, -0.20, 1.2]")},
                          Case{"far_right_low", "cfg/sim.yaml", start("[1.10, -0.25, 0.9]")},
                          Case{"centre_left", "cfg/sim.yaml", start("[0.88, 0.30, 1.1]")},
                          // 0.40 m toward the base: the IK's saturation step (docs/tuning.md).
                          Case{"toward_base", "cfg/sim.yaml", start("[0.48, -0.05, 1.0]")},
                          // 0.45 m toward it: the intercept posture as well.
                          Case{"far_toward_base", "cfg/sim.yaml", start("[0.43, -0.05, 0.95]")},
                          Case{"iiwa14_centre",
                               "cfg/sim.yaml",
                               {"robot.model=iiwa14", "sim.ball.start_position=[0.88, 0.0, 1.0]"}},
                          Case{"paper_scenario", "cfg/scenarios/paper.yaml", {}},
                          Case{
                              "tilt_lever_centre",  // off by default (docs/posture.md)
                              "cfg/sim.yaml",
                              {"law.tilt_lever=true", "sim.ball.start_position=[0.88, 0.0, 1.0]"}}),
        ::testing::ValuesIn(kEngines)),
    [](const ::testing::TestParamInfo<std::tuple<Case, const char*>>& p) {
      return std::string(std::get<0>(p.param).name) + "_" + std::get<1>(p.param);
    });

class ClosedLoopDeterminism : public ::testing::TestWithParam<const char*> {};

TEST_P(ClosedLoopDeterminism, SameSeedSameRunOtherSeedOtherRun) {
  const std::string file = JUGGLER_SOURCE_DIR "/cfg/sim.yaml";
  RunOptions options;
  options.duration_s = 15.0;
  options.progress = false;
  const cfg::DeploymentRegistry d = standard_deployments();
  const char* engine = GetParam();
  const Summary a = run(cfg::load_config(file, on(engine, {"seed=3"}), d), d, options).summary;
  const Summary b = run(cfg::load_config(file, on(engine, {"seed=3"}), d), d, options).summary;
  const Summary c = run(cfg::load_config(file, on(engine, {"seed=4"}), d), d, options).summary;
  EXPECT_GT(a.hits, 20u);
  EXPECT_EQ(a.hits, b.hits);
  EXPECT_EQ(a.lateral_rms_m, b.lateral_rms_m);  // bit-identical
  EXPECT_EQ(a.lateral_max_m, b.lateral_max_m);
  EXPECT_EQ(a.apex_height_mean_m, b.apex_height_mean_m);
  EXPECT_EQ(a.apex_height_std_m, b.apex_height_std_m);
  EXPECT_EQ(a.max_joint_velocity_ratio, b.max_joint_velocity_ratio);
  EXPECT_EQ(a.max_measured_joint_velocity_ratio, b.max_measured_joint_velocity_ratio);
  EXPECT_EQ(a.extra.at("estimator_restitution"), b.extra.at("estimator_restitution"));
  EXPECT_EQ(a.extra.at("estimator_drag_per_m"), b.extra.at("estimator_drag_per_m"));
  EXPECT_NE(a.lateral_rms_m, c.lateral_rms_m);  // the seed drives the camera noise
}

INSTANTIATE_TEST_SUITE_P(Engines, ClosedLoopDeterminism, ::testing::ValuesIn(kEngines),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param);
                         });

// A ball unlike the estimator's model (it says 0.85): with the online restitution estimate the
// apex holds its target within 5 %; with the configured value alone it does not (the contrast
// case shows this test can fail). 25 s each, the apex over the flights after 10 s. The contrast
// ball is 0.75: at 0.70 the configured-only run's lowest flight after 10 s rises 0.254 m in
// Simbody and 0.250 m in MuJoCo, on the stall verdict's line (half the 0.5 m target), which ends
// the MuJoCo run as stalled; at 0.75 both miss the apex by 14-15 % and rise 0.28-0.29 m.
struct UnknownBall {
  const char* name;
  double restitution;
  bool online;
};

void PrintTo(const UnknownBall& c, std::ostream* os) { *os << c.name; }

class ClosedLoopUnknownBall
    : public ::testing::TestWithParam<std::tuple<UnknownBall, const char*>> {};

TEST_P(ClosedLoopUnknownBall, ApexWithinFivePercentOnlyWithTheOnlineRestitution) {
  const UnknownBall& c = std::get<0>(GetParam());
  const char* engine = std::get<1>(GetParam());
  const cfg::DeploymentRegistry deployments = standard_deployments();
  const cfg::Config config = cfg::load_config(
      JUGGLER_SOURCE_DIR "/cfg/sim.yaml",
      on(engine, {"sim.ball.restitution=" + std::to_string(c.restitution),
                  std::string("estimator.restitution_online=") + (c.online ? "true" : "false")}),
      deployments);
  ASSERT_DOUBLE_EQ(config.estimator.restitution, 0.85);
  RunOptions options;
  options.duration_s = 25.0;
  options.progress = false;
  const RunResult r = run(config, deployments, options);
  const Summary& s = r.summary;
  std::printf("%s", to_text(s).c_str());
  const double target_m = config.law.apex_height_m;
  RecordProperty("apex_mm", static_cast<int>(s.apex_height_mean_m * 1000.0));
  RecordProperty("restitution_estimate_x1000",
                 static_cast<int>(s.extra.at("estimator_restitution") * 1000.0));
  ASSERT_FALSE(s.dropped) << "dropped at " << s.time_to_drop_s << " s";
  ASSERT_GT(s.apex_samples, 15u);
  EXPECT_EQ(r.exit_status, common::kExitOk);
  EXPECT_EQ(s.rt_heap_allocations, 0u);
  if (c.online) {
    EXPECT_NEAR(s.apex_height_mean_m, target_m, 0.05 * target_m);
    EXPECT_LT(s.apex_height_std_m, 0.02 * target_m);
    EXPECT_EQ(s.extra.at("estimator_restitution_online"), 1.0);
    EXPECT_GE(s.extra.at("estimator_restitution_measured"), 30.0);
    // What the estimator measures is the ball's restitution as the commanded paddle sees it: a
    // little below the plant's contact value, since the paddle recoils (docs/tuning.md; measured
    // 0.025 below); an arm that recoils less brings it closer.
    EXPECT_NEAR(s.extra.at("estimator_restitution"), c.restitution - 0.015, 0.03);
  } else {
    EXPECT_GT(std::abs(s.apex_height_mean_m - target_m), 0.05 * target_m);
    EXPECT_EQ(s.extra.at("estimator_restitution"), 0.85);
    EXPECT_EQ(s.extra.at("estimator_restitution_measured"), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    RestitutionMismatch, ClosedLoopUnknownBall,
    ::testing::Combine(::testing::Values(UnknownBall{"e070_online", 0.70, true},
                                         UnknownBall{"e092_online", 0.92, true},
                                         UnknownBall{"e075_configured_only", 0.75, false}),
                       ::testing::ValuesIn(kEngines)),
    [](const ::testing::TestParamInfo<std::tuple<UnknownBall, const char*>>& p) {
      return std::string(std::get<0>(p.param).name) + "_" + std::get<1>(p.param);
    });

// A tennis ball (58 g, 33 mm: the plant's k is 0.0166 /m) while the estimator's model says a
// table-tennis ball's drag (0.131 /m): the online drag estimate finds the ball's k, and the apex
// after settling is closer to its target than with the configured drag alone. The estimator is
// told the ball's radius, its online estimate off: with the table-tennis radius (0.02 m) the apex
// is 13 mm high whatever the drag (the law's contact height is a ball radius above the paddle;
// docs/tuning.md 1b), and the online radius (ClosedLoopUnknownRadius) takes up most of what the
// drag's error leaves.
// 25 s each.
struct DragRun {
  double apex_error_m = 0.0;
  double drag_per_m = 0.0;
  Summary summary;
};

DragRun run_tennis_ball(const char* engine, bool drag_online) {
  const cfg::DeploymentRegistry deployments = standard_deployments();
  const cfg::Config config = cfg::load_config(
      JUGGLER_SOURCE_DIR "/cfg/sim.yaml",
      on(engine, {"sim.ball.mass_kg=0.058", "sim.ball.radius_m=0.033", "sim.ball.restitution=0.8",
                  "estimator.ball_radius_m=0.033", "estimator.radius_online=false",
                  std::string("estimator.drag_online=") + (drag_online ? "true" : "false")}),
      deployments);
  EXPECT_NEAR(config.estimator.drag_per_m, 0.1312, 1e-4);
  RunOptions options;
  options.duration_s = 25.0;
  options.progress = false;
  const RunResult r = run(config, deployments, options);
  DragRun out;
  out.summary = r.summary;
  const Summary& s = r.summary;
  std::printf("%s", to_text(s).c_str());
  EXPECT_FALSE(s.dropped) << "dropped at " << s.time_to_drop_s << " s";
  EXPECT_EQ(r.exit_status, common::kExitOk);
  EXPECT_EQ(s.rt_heap_allocations, 0u);
  EXPECT_GT(s.apex_samples, 15u);
  out.apex_error_m = std::abs(s.apex_height_mean_m - config.law.apex_height_m);
  out.drag_per_m = s.extra.at("estimator_drag_per_m");
  return out;
}

class ClosedLoopUnknownDrag : public ::testing::TestWithParam<const char*> {};

TEST_P(ClosedLoopUnknownDrag, TennisBallDragEstimatedAndApexCloser) {
  constexpr double kPi = 3.14159265358979323846;
  const double plant_k = 0.5 * 1.2 * 0.47 * kPi * 0.033 * 0.033 / 0.058;  // sim::drag_per_m
  const DragRun online = run_tennis_ball(GetParam(), true);
  const DragRun configured = run_tennis_ball(GetParam(), false);
  RecordProperty("drag_estimate_x10000", static_cast<int>(online.drag_per_m * 10000.0));
  RecordProperty("apex_error_online_um", static_cast<int>(online.apex_error_m * 1e6));
  RecordProperty("apex_error_configured_um", static_cast<int>(configured.apex_error_m * 1e6));
  std::printf(
      "[ measured ] plant k %.4f /m, estimate %.4f /m; apex error %.1f mm online, %.1f mm "
      "with the configured drag\n",
      plant_k, online.drag_per_m, 1000.0 * online.apex_error_m, 1000.0 * configured.apex_error_m);
  EXPECT_EQ(online.summary.extra.at("estimator_drag_online"), 1.0);
  EXPECT_GE(online.summary.extra.at("estimator_drag_measured"), 30.0);
  // Measured 0.0171 (3 % off). One flight's k has a standard error of about 0.04 /m here, the
  // mean of ~45 flights about 0.006 /m: the bound is 2.5 of those (the prior is 0.115 off).
  EXPECT_NEAR(online.drag_per_m, plant_k, 0.015);
  EXPECT_EQ(configured.drag_per_m, 0.1312);
  EXPECT_EQ(configured.summary.extra.at("estimator_drag_measured"), 0.0);
  // Measured 6.0 mm against 8.3 mm; each mean's own scatter is about 0.3 mm.
  EXPECT_LT(online.apex_error_m, configured.apex_error_m - 0.001);
  EXPECT_LT(online.apex_error_m, 0.02 * 0.5);
}

INSTANTIATE_TEST_SUITE_P(Engines, ClosedLoopUnknownDrag, ::testing::ValuesIn(kEngines),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param);
                         });

// A tennis ball (58 g, 33 mm) while the estimator's prior says a table-tennis ball's radius
// (0.02 m): with the radius estimated online (the contact height, from where each bounce's
// incoming and outgoing flights meet) the apex is within 10 mm of its target; with the prior
// alone it is 15-18 mm high (the law starts the climb a ball radius above the paddle). 25 s each.
class ClosedLoopUnknownRadius : public ::testing::TestWithParam<const char*> {};

TEST_P(ClosedLoopUnknownRadius, TennisBallRadiusEstimatedAndApexWithinTenMillimetres) {
  const cfg::DeploymentRegistry deployments = standard_deployments();
  auto tennis = [&](bool radius_online) {
    const cfg::Config config = cfg::load_config(
        JUGGLER_SOURCE_DIR "/cfg/sim.yaml",
        on(GetParam(),
           {"sim.ball.mass_kg=0.058", "sim.ball.radius_m=0.033", "sim.ball.restitution=0.8",
            std::string("estimator.radius_online=") + (radius_online ? "true" : "false")}),
        deployments);
    EXPECT_DOUBLE_EQ(config.estimator.ball_radius_m, 0.02);
    RunOptions options;
    options.duration_s = 25.0;
    options.progress = false;
    const RunResult r = run(config, deployments, options);
    std::printf("%s", to_text(r.summary).c_str());
    EXPECT_FALSE(r.summary.dropped) << "dropped at " << r.summary.time_to_drop_s << " s";
    EXPECT_EQ(r.exit_status, common::kExitOk);
    EXPECT_EQ(r.summary.rt_heap_allocations, 0u);
    EXPECT_GT(r.summary.apex_samples, 15u);
    return r.summary;
  };
  const Summary online = tennis(true);
  const Summary prior = tennis(false);
  const double error_online = online.apex_height_mean_m - 0.5;
  const double error_prior = prior.apex_height_mean_m - 0.5;
  const double radius = online.extra.at("estimator_ball_radius_m");
  std::printf("[ measured ] radius estimate %.4f m; apex error %+.1f mm online, %+.1f mm prior\n",
              radius, 1e3 * error_online, 1e3 * error_prior);
  RecordProperty("radius_estimate_um", static_cast<int>(radius * 1e6));
  RecordProperty("apex_error_online_um", static_cast<int>(error_online * 1e6));
  RecordProperty("apex_error_prior_um", static_cast<int>(error_prior * 1e6));
  EXPECT_EQ(online.extra.at("estimator_radius_online"), 1.0);
  EXPECT_GE(online.extra.at("estimator_radius_measured"), 30.0);
  // The contact height the flights give: the radius less the contact's give (measured 30 mm on
  // Simbody).
  EXPECT_GT(radius, 0.026);
  EXPECT_LT(radius, 0.035);
  EXPECT_LT(std::abs(error_online), 0.010);
  EXPECT_GT(error_prior, 0.010);
  EXPECT_EQ(prior.extra.at("estimator_ball_radius_m"), 0.02);
  EXPECT_EQ(prior.extra.at("estimator_radius_measured"), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Engines, ClosedLoopUnknownRadius, ::testing::ValuesIn(kEngines),
                         [](const ::testing::TestParamInfo<const char*>& p) {
                           return std::string(p.param);
                         });

}  // namespace
}  // namespace juggler::app
