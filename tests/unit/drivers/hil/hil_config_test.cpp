// The hil/lab section's live-state key, `dds.state_rate_hz`, through the real config loader and the
// shipped configs: its default with each ball transport and its one-line errors.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/hil/hil_config.hpp"
#include "juggler/sim/sim_config.hpp"

namespace juggler::hil {
namespace {

const std::string kCfg = JUGGLER_SOURCE_DIR "/cfg/";

cfg::DeploymentRegistry registry() {
  cfg::DeploymentRegistry r;
  r.add(sim::section_entry());
  r.add(hil_section_entry());
  r.add(lab_section_entry());
  return r;
}

double state_rate(const std::string& file, const std::vector<std::string>& sets = {}) {
  const cfg::Config c = cfg::load_config(kCfg + file, sets, registry());
  return cfg::backend_settings<HilSettings>(c).dds.state_rate_hz;
}

std::string error_of(const std::string& file, const std::vector<std::string>& sets) {
  try {
    (void)cfg::load_config(kCfg + file, sets, registry());
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HilStateRate, IsOffByDefaultWithTheBallOverDds) {
  EXPECT_EQ(state_rate("hil-dds.yaml"), 0.0);
  EXPECT_EQ(state_rate("lab.yaml"), 0.0);
  EXPECT_EQ(state_rate("hil-dds.yaml", {"hil.dds.state_rate_hz=0"}), 0.0);
  EXPECT_EQ(state_rate("hil-dds.yaml", {"hil.dds.state_rate_hz=1000"}), 1000.0);
  EXPECT_EQ(state_rate("hil-dds.yaml", {"hil.dds.state_rate_hz=12.5"}), 12.5);
}

TEST(HilStateRate, IsOffWithTheBallOverCanUnlessAsked) {
  EXPECT_EQ(state_rate("hil-vcan.yaml"), 0.0);
  EXPECT_EQ(state_rate("lab-can.yaml"), 0.0);
  EXPECT_EQ(state_rate("hil-vcan.yaml", {"hil.dds.state_rate_hz=50"}), 50.0);
  EXPECT_EQ(state_rate("hil-dds.yaml", {"hil.ball_transport=can", "hil.dds.state_rate_hz=20"}),
            20.0);
}

TEST(HilStateRate, RefusesABadRateInOneLine) {
  const std::string expected_1ms =
      "hil.dds.state_rate_hz: expected 0 (off) or a rate in [0.1, 1000] Hz (at most the control "
      "rate, 1 / fri.send_period_s), got ";
  for (const auto& [value, shown] : std::vector<std::pair<std::string, std::string>>{
           {"-1", "-1"}, {"0.05", "0.05"}, {"1001", "1001"}}) {
    const std::string e = error_of("hil-dds.yaml", {"hil.dds.state_rate_hz=" + value});
    EXPECT_NE(e.find(expected_1ms + shown), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
  // The control rate is the FRI send period's: 500 Hz at 2 ms.
  const std::string e =
      error_of("hil-dds.yaml", {"hil.fri.send_period_s=0.002", "hil.dds.state_rate_hz=600"});
  EXPECT_NE(e.find("hil.dds.state_rate_hz: expected 0 (off) or a rate in [0.1, 500] Hz"),
            std::string::npos)
      << e;
  const std::string text = error_of("hil-dds.yaml", {"hil.dds.state_rate_hz=fast"});
  EXPECT_NE(text.find("hil.dds.state_rate_hz: expected a number"), std::string::npos) << text;
}

}  // namespace
}  // namespace juggler::hil
