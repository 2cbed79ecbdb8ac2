// Each fixture in malformed/ shows one defect (most over the shipped cfg/sim.yaml through `base:`):
// loading it throws one line naming the file and line that wrote the defect, the key, and what
// was expected.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <ostream>
#include <set>
#include <string>

#include "juggler/cfg/config.hpp"
#include "sim_registry.hpp"

namespace juggler::cfg {
namespace {

const std::string kDir = std::string(JUGGLER_SOURCE_DIR) + "/tests/unit/cfg/malformed/";

struct Malformed {
  const char* fixture;  ///< in malformed/
  const char* file;     ///< the file the error names, relative to malformed/ ("" = the fixture)
  int line;
  const char* key;
  const char* expected;  ///< a phrase of the message
};

const Malformed kCases[] = {
    {"unknown_key.yaml", "", 4, "law.kp",
     "unknown key (did you mean Kp?); expected one of mode, Kp, Kv"},
    {"unknown_section.yaml", "", 4, "sim.cameras", "unknown key (did you mean camera?)"},
    {"unknown_top_section.yaml", "", 3, "estimater", "unknown key (did you mean estimator?)"},
    {"misplaced_key.yaml", "", 4, "supervisor.gate_chi2",
     "unknown key; expected one of homing_speed_scale"},
    {"string_for_number.yaml", "", 4, "sim.period_s",
     "expected a number in [0.0001, 0.1], got fast"},
    {"quoted_number.yaml", "", 4, "sim.camera.rate_hz",
     "expected a number in [1, 2000], got the string \"200\""},
    {"scalar_for_list.yaml", "", 4, "law.center", "expected a list of 2 numbers, got 0.88"},
    {"list_wrong_length.yaml", "", 5, "sim.ball.start_position",
     "expected a list of 3 numbers, got a list of 2 items"},
    {"list_for_number.yaml", "", 4, "sim.camera.rate_hz",
     "expected a number in [1, 2000], got a list of 1 item"},
    {"infinite.yaml", "", 4, "law.Kp", "expected a finite number >= 0, got .inf"},
    {"nan_in_list.yaml", "", 5, "sim.ball.start_velocity[1]", "expected a finite number, got .nan"},
    {"period_out_of_range.yaml", "", 4, "sim.period_s",
     "expected a number in [0.0001, 0.1], got 0.5"},
    {"negative_gain.yaml", "", 4, "law.Kv", "expected a number >= 0, got -1"},
    {"zero_speed_cap.yaml", "", 4, "law.s", "expected a number > 0, got 0"},
    {"dropout_certain.yaml", "", 4, "sim.camera.dropout_probability",
     "expected a number in [0, 1), got 1"},
    {"negative_seed.yaml", "", 3, "seed", "expected an integer >= 0, got -1"},
    {"fractional_seed.yaml", "", 3, "seed", "expected an integer >= 0, got 1.5"},
    {"missing_required.yaml", "", 3, "robot.model", "missing required key"},
    {"unknown_robot.yaml", "", 4, "robot.model",
     "expected one of iiwa14, iiwa7, or a model file path, got iiwa99"},
    {"missing_model_file.yaml", "", 4, "robot.model",
     "expected a readable model file, got robots/nope.yaml"},
    {"broken_model_file.yaml", "parts/no_joints.yaml", 4, "joints",
     "expected a list of 7 joints, got a list of 0 items"},
    {"syntax_error.yaml", "", 4, "YAML",
     "expected valid YAML syntax, got end of map flow not found"},
    {"bad_mode.yaml", "", 4, "law.mode", "expected one of paper, regulated, got papr"},
    {"engine_unknown.yaml", "", 4, "sim.engine", "expected one of simbody, mujoco, got bullet"},
    {"bad_deployment.yaml", "", 3, "deployment", "expected one of sim, got moon"},
    {"old_period_key.yaml", "", 4, "control.period_s",
     "expected the period in the deployment's section (it is the arm's send period: sim.period_s"},
    {"old_camera_section.yaml", "", 3, "camera",
     "expected sim.camera (the section moved into the sim section), got camera at the top level"},
    {"duplicate_key.yaml", "", 4, "seed", "expected each key once, got it again (first at line 3)"},
    {"base_missing.yaml", "", 2, "base", "expected a readable YAML file"},
    {"base_cycle.yaml", "", 2, "base", "got a cycle back to"},
    {"base_not_string.yaml", "", 2, "base", "expected a string, got a list of 1 item"},
    {"section_not_map.yaml", "", 4, "sim.camera", "expected a map, got 200"},
    {"null_section.yaml", "", 3, "law", "expected a map, got null"},
    {"empty_file.yaml", "", 0, "YAML", "expected a map of keys, got null"},
    {"inherited_defect.yaml", "parts/negative_radius.yaml", 5, "sim.ball.radius_m",
     "expected a number in [0.005, 0.2], got -0.02"},
    {"damping_order.yaml", "", 4, "ik.damping", "expected at most ik.damping_max (0.2), got 0.5"},
    {"zero_damping.yaml", "", 4, "ik.damping", "expected a number in (0, 1], got 0"},
    {"realtime_priority.yaml", "", 4, "realtime.priority",
     "expected an integer in [1, 99], got 100"},
    {"not_a_bool.yaml", "", 4, "realtime.lock_memory",
     "expected true or false, got the string \"yes\""},
    {"recorder_cycles.yaml", "", 4, "recorder.cycles", "expected an integer in [1, 20000], got 0"},
};

void PrintTo(const Malformed& c, std::ostream* out) { *out << c.fixture; }

class CfgMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(CfgMalformed, ThrowsOneLineNamingFileLineKeyAndExpectation) {
  const Malformed& c = GetParam();
  const std::string fixture = kDir + c.fixture;
  std::string error;
  try {
    (void)load_config(fixture, {}, testing::sim_registry());
  } catch (const ConfigError& e) {
    error = e.what();
  }
  ASSERT_FALSE(error.empty()) << fixture << " loaded";
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  const std::string file = *c.file != '\0' ? kDir + c.file : fixture;
  const std::string where = file + ":" + std::to_string(c.line) + ": " + c.key + ": ";
  EXPECT_EQ(error.rfind(where, 0), 0U)
      << "expected it to start with " << where << "\n got " << error;
  EXPECT_NE(error.find(c.expected), std::string::npos)
      << "expected " << c.expected << "\n got " << error;
}

INSTANTIATE_TEST_SUITE_P(Fixtures, CfgMalformed, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Malformed>& param_info) {
                           return std::filesystem::path(param_info.param.fixture).stem().string();
                         });

TEST(CfgMalformedFixtures, EveryFixtureHasACase) {
  std::set<std::string> fixtures;
  for (const auto& entry : std::filesystem::directory_iterator(kDir)) {
    if (entry.path().extension() == ".yaml") fixtures.insert(entry.path().filename().string());
  }
  std::set<std::string> cases;
  for (const Malformed& c : kCases) cases.insert(c.fixture);
  EXPECT_EQ(fixtures, cases);
  EXPECT_GE(cases.size(), 18U);
}

}  // namespace
}  // namespace juggler::cfg
