#pragma once
// Helpers of the tests that read telemetry files (telemetry.csv, flight-recorder dumps).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "deployments.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/core/estimator.hpp"
#include "juggler/core/supervisor.hpp"
#include "juggler/hal/deployment.hpp"
#include "scratch_dir.hpp"

namespace juggler::app::test_support {

namespace fs = std::filesystem;

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(item);
  return out;
}

// The CSV as a header and rows of named fields.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

inline Csv read_csv(const fs::path& file) {
  Csv csv;
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  csv.header = split(line);
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    EXPECT_EQ(fields.size(), csv.header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < fields.size() && i < csv.header.size(); ++i) {
      row[csv.header[i]] = fields[i];
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

inline hal::TelemetryRow row_at(hal::Nanos run_start, hal::Nanos stamp, core::Mode mode,
                                core::EstimatorHealth health) {
  hal::TelemetryRow r{};
  r.run_start_ns = run_start;
  r.has_truth = false;
  r.cycle.stamp_ns = stamp;
  r.cycle.mode = static_cast<std::uint8_t>(mode);
  r.cycle.health = static_cast<std::uint8_t>(health);
  r.cycle.ball_position_m = hal::Vec3{{0.9, 0.1, 1.2}};
  r.cycle.ball_velocity_mps = hal::Vec3{{0.0, 0.0, -1.5}};
  const double nan = std::nan("");
  r.cycle.observation_m = hal::Vec3{{nan, nan, nan}};
  return r;
}

inline const core::RobotModel& iiwa7() {
  static const cfg::Config config =
      cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", {}, standard_deployments());
  return config.robot;
}

}  // namespace juggler::app::test_support
