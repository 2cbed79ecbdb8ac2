// The emulator's config: the strict axis-delta check and the FAIR fault as cfg/emulator.yaml
// ships them, set by `--set`, and refused with one line when out of range.
#include "emulator/emulator_config.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace juggler::emu {
namespace {

const std::string kConfig = std::string(JUGGLER_SOURCE_DIR) + "/cfg/emulator.yaml";
const std::string kDataDir = std::string(JUGGLER_SOURCE_DIR) + "/cfg";

TEST(EmulatorConfig, ShipsTheAxisDeltaCheckWithoutSlackAndNoFairFault) {
  const EmulatorConfig c = load_emulator_config(kConfig, {}, kDataDir);
  EXPECT_EQ(c.fri.delta_slack, 1.0);
  EXPECT_FALSE(c.fri.command_at_fair);
  EXPECT_LT(c.fri_quality.fair_at_s, 0.0);
  // The check holds commands to the robot model's own limits.
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_EQ(c.fri.qd_max_rad_s[j], c.robot.joints[j].qd_max_rad_s);
    EXPECT_EQ(c.fri.qdd_max_rad_s2[j], c.robot.joints[j].qdd_max_rad_s2);
    EXPECT_EQ(c.fri.q_max_rad[j], c.robot.joints[j].q_max_rad);
  }
}

TEST(EmulatorConfig, ThePlantStartsAtHomeInAutUnlessConfigured) {
  const EmulatorConfig home = load_emulator_config(kConfig, {}, kDataDir);
  EXPECT_EQ(home.start_q_rad, home.robot.q_home_rad);
  EXPECT_EQ(home.fri.operation_mode, fri::OperationMode::kAutomatic);
  const EmulatorConfig c = load_emulator_config(
      kConfig, {"run.start_q_rad=[0.1, 1.0, 0.2, -1.5, 0.3, -1.0, 0.4]", "fri.operation_mode=T1"},
      kDataDir);
  EXPECT_EQ(c.start_q_rad[0], 0.1);
  EXPECT_EQ(c.start_q_rad[6], 0.4);
  EXPECT_EQ(c.fri.operation_mode, fri::OperationMode::kT1);
}

TEST(EmulatorConfig, AStartOutsideTheJointLimitsIsOneLineNamingTheJoint) {
  std::string what;
  try {
    (void)load_emulator_config(kConfig, {"run.start_q_rad=[0, 1, 0, -2.5, 0, -1, 0]"}, kDataDir);
  } catch (const std::exception& e) {
    what = e.what();
  }
  EXPECT_EQ(what,
            "--set:0: run.start_q_rad[3]: expected a position inside A4's limits [-2.0944, "
            "2.0944] rad, got -2.5");
}

TEST(EmulatorConfig, TheFairFaultAndTheSlackAreSetByOverrides) {
  const EmulatorConfig c =
      load_emulator_config(kConfig,
                           {"faults.fri.command_at_fair=true", "faults.fri.fair_at_s=3",
                            "faults.fri.fair_s=0.5", "fri.delta_slack=1.5"},
                           kDataDir);
  EXPECT_TRUE(c.fri.command_at_fair);
  EXPECT_EQ(c.fri_quality.fair_at_s, 3.0);
  EXPECT_EQ(c.fri_quality.fair_s, 0.5);
  EXPECT_EQ(c.fri.delta_slack, 1.5);
}

TEST(EmulatorConfig, ASlackBelowOneIsRefusedWithItsKey) {
  try {
    (void)load_emulator_config(kConfig, {"fri.delta_slack=0.9"}, kDataDir);
    FAIL() << "accepted fri.delta_slack=0.9";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("fri.delta_slack"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(EmulatorConfig, ANegativeFairWindowLengthIsRefusedWithItsKey) {
  try {
    (void)load_emulator_config(kConfig, {"faults.fri.fair_s=-1"}, kDataDir);
    FAIL() << "accepted faults.fri.fair_s=-1";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("faults.fri.fair_s"), std::string::npos) << e.what();
  }
}

TEST(EmulatorConfig, TheFriSendPeriodIsSimPeriodSInSeconds) {
  const EmulatorConfig c = load_emulator_config(kConfig, {"sim.period_s=0.005"}, kDataDir);
  EXPECT_EQ(c.fri.send_period_s, 0.005);
  EXPECT_EQ(c.world.period_s, 0.005);
}

TEST(EmulatorConfig, APeriodFriCannotSendIsRefusedWithItsKey) {
  try {
    (void)load_emulator_config(kConfig, {"sim.period_s=0.003"}, kDataDir);
    FAIL() << "accepted sim.period_s=0.003";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(
        what.find("sim.period_s: expected an FRI send period of 0.001, 0.002, 0.005 or 0.01 s"),
        std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace juggler::emu
