// DIR/telemetry.csv: the time into the run in every deployment and the monotonic stamp beside it
// on a real clock, mode and health by name, no estimate as nan (README "telemetry.csv").
#include "telemetry_log.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "deployments.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/core/estimator.hpp"
#include "juggler/core/supervisor.hpp"
#include "run.hpp"
#include "telemetry_test_support.hpp"

namespace juggler::app {
namespace {

using test_support::Csv;
using test_support::iiwa7;
using test_support::read_csv;
using test_support::row_at;

std::filesystem::path scratch_dir() {
  return juggler::testing::scratch_dir("juggler_telemetry_log_tests");
}
namespace fs = std::filesystem;

TEST(TelemetryLog, OnAMonotonicClockCountsTFromTheRunStartAndKeepsTheStamp) {
  const fs::path dir = scratch_dir();
  const hal::Nanos start = 530'970'000'000;  // a machine up for 530.97 s
  {
    TelemetryLog log(dir.string(), iiwa7(), 0.88, 0.0, 0.001, true);
    log.consume(
        row_at(start, start + 1'000'000, core::Mode::kHoming, core::EstimatorHealth::kNoTrack));
    log.consume(row_at(start, start + 2'500'000'000, core::Mode::kJuggling,
                       core::EstimatorHealth::kTracking));
    log.finish();
  }
  const Csv csv = read_csv(dir / "telemetry.csv");
  ASSERT_GE(csv.header.size(), 4U);
  EXPECT_EQ(std::vector<std::string>(csv.header.begin(), csv.header.begin() + 4),
            (std::vector<std::string>{"t_s", "stamp_s", "mode", "health"}));
  ASSERT_EQ(csv.rows.size(), 2U);
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[0].at("t_s")), 0.001);
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[0].at("stamp_s")), 530.971);
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[1].at("t_s")), 2.5);
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[1].at("stamp_s")), 533.47);
  EXPECT_EQ(csv.rows[0].at("mode"), "HOMING");
  EXPECT_EQ(csv.rows[0].at("health"), "NO_TRACK");
  EXPECT_EQ(csv.rows[1].at("mode"), "JUGGLING");
  EXPECT_EQ(csv.rows[1].at("health"), "TRACKING");
  // No track: no estimate, and without ground truth no lateral distance either.
  for (const char* c : {"est_x", "est_y", "est_z", "est_vz", "lateral_m"}) {
    EXPECT_EQ(csv.rows[0].at(c), "nan") << c;
  }
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[1].at("est_z")), 1.2);
  EXPECT_DOUBLE_EQ(std::stod(csv.rows[1].at("est_vz")), -1.5);
  EXPECT_NEAR(std::stod(csv.rows[1].at("lateral_m")), std::hypot(0.02, 0.1), 1e-12);
  for (const char* c : {"ball_x", "ball_y", "ball_z", "obs_x", "obs_y", "obs_z"}) {
    EXPECT_EQ(csv.rows[1].at(c), "nan") << c;
  }
}

TEST(TelemetryLog, WritesEveryModeAndHealthByName) {
  const fs::path dir = scratch_dir();
  {
    TelemetryLog log(dir.string(), iiwa7(), 0.88, 0.0, 0.001, false);
    for (std::size_t k = 0; k < core::kModeKinds; ++k) {
      log.consume(row_at(0, static_cast<hal::Nanos>(k + 1) * 1'000'000, static_cast<core::Mode>(k),
                         static_cast<core::EstimatorHealth>(k % core::kEstimatorHealthKinds)));
    }
    log.finish();
  }
  const Csv csv = read_csv(dir / "telemetry.csv");
  ASSERT_EQ(csv.rows.size(), core::kModeKinds);
  std::set<std::string> healths;
  for (std::size_t k = 0; k < core::kModeKinds; ++k) {
    EXPECT_EQ(csv.rows[k].at("mode"), core::to_string(static_cast<core::Mode>(k)));
    healths.insert(csv.rows[k].at("health"));
  }
  EXPECT_EQ(healths,
            (std::set<std::string>{"NO_TRACK", "TRACKING", "COASTING", "LOST", "REACQUIRING"}));
  EXPECT_EQ(csv.rows.back().at("mode"), "AT_HOME");
}

// Every column, in order, of a simulated run's CSV (the README's table lists them).
const char* const kSimHeader =
    "t_s,mode,health,ball_x,ball_y,ball_z,est_x,est_y,est_z,est_vz,paddle_x,paddle_y,paddle_z,"
    "lateral_m,hits,qd_ratio_cmd,qd_ratio_measured,limit_flags,l_eff,core_step_ns,"
    "q1,q2,q3,q4,q5,q6,q7,q_cmd1,q_cmd2,q_cmd3,q_cmd4,q_cmd5,q_cmd6,q_cmd7,"
    "faults,est_impacts,obs_x,obs_y,obs_z,est_restitution,est_ball_radius_m,operation_mode";

TEST(TelemetryLog, ASimRunStartsAtZeroWithNamesAndNoEstimateAsNan) {
  const fs::path dir = scratch_dir();
  const cfg::DeploymentRegistry registry = standard_deployments();
  const cfg::Config config = cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", {}, registry);
  RunOptions options;
  options.duration_s = 2.0;
  options.progress = false;
  options.log_dir = (dir / "log").string();
  const RunResult r = run(config, registry, options);
  ASSERT_EQ(r.summary.extra.at("telemetry_dropped"), 0.0);

  std::ifstream in(dir / "log" / "telemetry.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, kSimHeader);  // no stamp_s on simulated time
  in.close();
  const Csv csv = read_csv(dir / "log" / "telemetry.csv");
  ASSERT_GT(csv.rows.size(), 1000U);
  const double t0 = std::stod(csv.rows.front().at("t_s"));
  EXPECT_GE(t0, 0.0);
  EXPECT_LE(t0, 0.0011);  // the first state, one period into the run
  EXPECT_NEAR(std::stod(csv.rows.back().at("t_s")), r.summary.sim_time_s, 0.0011);

  std::set<std::string> modes_known, healths_known, modes, healths;
  for (std::size_t k = 0; k < core::kModeKinds; ++k) {
    modes_known.insert(core::to_string(static_cast<core::Mode>(k)));
  }
  for (std::size_t k = 0; k < core::kEstimatorHealthKinds; ++k) {
    healths_known.insert(core::to_string(static_cast<core::EstimatorHealth>(k)));
  }
  std::size_t no_track = 0;
  for (const auto& row : csv.rows) {
    modes.insert(row.at("mode"));
    healths.insert(row.at("health"));
    const bool none = row.at("health") == "NO_TRACK";
    no_track += none ? 1 : 0;
    for (const char* c : {"est_x", "est_y", "est_z", "est_vz"}) {
      // nan exactly while there is no track; a number otherwise
      EXPECT_EQ(row.at(c) == "nan", none) << c << " at t_s " << row.at("t_s");
    }
    EXPECT_NE(row.at("lateral_m"), "nan");  // the true ball's, in simulation
  }
  for (const std::string& m : modes) EXPECT_EQ(modes_known.count(m), 1U) << m;
  for (const std::string& h : healths) EXPECT_EQ(healths_known.count(h), 1U) << h;
  EXPECT_EQ(modes.count("JUGGLING"), 1U);
  EXPECT_EQ(csv.rows.front().at("health"), "NO_TRACK");  // before the camera's second frame
  EXPECT_GT(no_track, 0U);
  EXPECT_EQ(healths.count("TRACKING"), 1U);
}

}  // namespace
}  // namespace juggler::app
