// The emulator's summary: its JSON through the one JSON library, its counters in their order.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "emulator/emulator.hpp"

namespace juggler::emu {
namespace {

TEST(EmulatorSummary, JsonHoldsEveryCounterInOrderAndTheFiguresAsWritten) {
  EmulatorSummary s;
  s.run_time_s = 2.5;
  s.periods = 2500;
  s.first_commanding_active_s = -1.0;  // never
  s.ball_releases_s = {0.5, 1.75};
  s.counters = {{"fri_sent", 2500.0},
                {"fri_answers", 2499.0},
                {"ball_height_m", 0.123456789123},
                {"camera_dropouts", std::nan("")}};
  s.axis_delta_stops.push_back({1.5, false, true, false, 1.25, 4, 0.5, 2, 0});
  s.events.push_back({0.1, 100.1, "IDLE", "MONITORING_WAIT", "EXCELLENT", 0.0, 0.0, 0.0, 0, 0.0});
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(to_json(s));
  EXPECT_EQ(j["periods"], 2500);
  EXPECT_EQ(j["run_time_s"], 2.5);
  EXPECT_EQ(j["first_commanding_active_s"], -1);
  EXPECT_EQ(j["balls_released"], 2);
  EXPECT_EQ(j["ball_releases_s"][1], 1.75);
  const nlohmann::ordered_json& c = j["counters"];
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c.begin().key(), "fri_sent");
  EXPECT_EQ(c["fri_answers"], 2499);
  EXPECT_EQ(c["ball_height_m"], 0.123456789);   // nine significant digits
  EXPECT_TRUE(c["camera_dropouts"].is_null());  // not "nan": the file stays JSON
  EXPECT_EQ(j["axis_delta_stops"][0]["velocity_joint"], 4);
  EXPECT_EQ(j["axis_delta_stops"][0]["velocity"], true);
  EXPECT_EQ(j["events"][0]["to"], "MONITORING_WAIT");
  EXPECT_EQ(j["time_in_session_s"].begin().key(), "IDLE");
}

}  // namespace
}  // namespace juggler::emu
