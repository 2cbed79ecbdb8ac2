// The `can:` section readers: defaults, every key, and one-line errors at the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "juggler/can/can_config.hpp"

namespace juggler::can {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const auto path =
      std::filesystem::temp_directory_path() / ("juggler_can_config_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

CanParams read(const std::string& name, const std::string& text) {
  const cfg::Tree root = cfg::read_yaml(write(name, text), {}, "");
  cfg::Map top(root, "");
  CanParams p;
  top.section("can", [&](cfg::Map& m) { read_can_section(m, p); });
  top.done();
  return p;
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    (void)read(name, text);
  } catch (const cfg::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CanConfig, ReadsEveryKey) {
  const CanParams p = read(
      "all",
      "can:\n  interface: can1\n  id_base: 0x400\n  trackers: [0, 3, 15]\n"
      "  max_age_s: 0.05\n  pair_window_s: 0.02\n  max_abs_position_m: 2.5\n  max_sigma_m: 0.1\n"
      "  min_quality_pct: 20\n  max_counter_jump: 2\n  silent_timeout_s: 0.2\n"
      "  kernel_filter: false\n  error_frames: false\n");
  EXPECT_EQ(p.interface, "can1");
  EXPECT_EQ(p.check.id_base, 0x400u);
  ASSERT_EQ(p.check.tracker_count, 3u);
  EXPECT_EQ(p.check.tracker_ids[2], 15u);
  EXPECT_EQ(p.check.max_age_ns, 50'000'000);
  EXPECT_EQ(p.check.pair_window_ns, 20'000'000);
  EXPECT_DOUBLE_EQ(p.check.max_abs_position_m, 2.5);
  EXPECT_DOUBLE_EQ(p.check.max_sigma_m, 0.1);
  EXPECT_EQ(p.check.min_quality_pct, 20);
  EXPECT_EQ(p.check.max_counter_jump, 2u);
  EXPECT_EQ(p.check.silent_timeout_ns, 200'000'000);
  EXPECT_FALSE(p.kernel_filter);
  EXPECT_FALSE(p.error_frames);
  EXPECT_STREQ(invalid_params(p.check), "");
}

TEST(CanConfig, DefaultsAreTheDocumentedOnes) {
  const CanParams p = read("defaults", "can: {}\n");
  EXPECT_EQ(p.interface, "vcan0");
  EXPECT_EQ(p.check.id_base, 0x300u);
  EXPECT_EQ(p.check.tracker_count, 1u);
  EXPECT_EQ(p.check.tracker_ids[0], 1u);
  EXPECT_EQ(p.check.max_age_ns, 100'000'000);
  EXPECT_EQ(p.check.silent_timeout_ns, 100'000'000);
  EXPECT_TRUE(p.kernel_filter);
  EXPECT_TRUE(p.error_frames);
}

TEST(CanConfig, BadValuesAreOneLineErrorsAtTheirKey) {
  EXPECT_NE(error_of("base", "can:\n  id_base: 0x7F1\n")
                .find(":2: can.id_base: expected an even 11-bit CAN id"),
            std::string::npos);
  EXPECT_NE(error_of("hex", "can:\n  id_base: 0xZZ\n").find("can.id_base"), std::string::npos);
  EXPECT_NE(error_of("dup", "can:\n  trackers: [1, 1]\n")
                .find("expected distinct tracker ids, got 1 twice"),
            std::string::npos);
  EXPECT_NE(error_of("range", "can:\n  trackers: [16]\n")
                .find("can.trackers[0]: expected an integer in [0, 15]"),
            std::string::npos);
  EXPECT_NE(error_of("many", "can:\n  trackers: [0, 1, 2, 3, 4, 5, 6, 7, 8]\n")
                .find("1 to 8 tracker ids"),
            std::string::npos);
  EXPECT_NE(error_of("iface", "can:\n  interface: \"\"\n")
                .find("can.interface: expected a network interface name"),
            std::string::npos);
  EXPECT_NE(error_of("unknown", "can:\n  bitrate: 500000\n").find("can.bitrate"),
            std::string::npos);
  EXPECT_NE(error_of("age", "can:\n  max_age_s: 1.0\n").find("can.max_age_s"), std::string::npos);
}

TEST(CanConfig, ThePublisherSection) {
  const cfg::Tree root = cfg::read_yaml(
      write("pub", "can:\n  interface: vcan1\n  id_base: 512\n  tracker_id: 7\n"), {}, "");
  cfg::Map top(root, "");
  CanPublisherParams p;
  top.section("can", [&](cfg::Map& m) { read_can_publisher_section(m, p); });
  EXPECT_EQ(p.interface, "vcan1");
  EXPECT_EQ(p.id_base, 512u);
  EXPECT_EQ(p.tracker_id, 7u);
}

}  // namespace
}  // namespace juggler::can
