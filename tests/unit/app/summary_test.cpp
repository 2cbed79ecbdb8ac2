// The typed run summary: the JSON written and read back through one library, and the counter
// structs flattened into the summary's name/value pairs from their own field lists.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "juggler/common/exit_codes.hpp"
#include "juggler/core/estimator.hpp"
#include "juggler/episodes/draws.hpp"
#include "juggler/episodes/pool.hpp"
#include "juggler/episodes/resume.hpp"
#include "juggler/episodes/spec.hpp"
#include "juggler/episodes/stats.hpp"
#include "juggler/episodes/table.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/hal/fields.hpp"
#include "metrics.hpp"

namespace juggler::app {
namespace {

Summary some_summary() {
  Summary s;
  s.deployment = "hil";
  s.scored_from_truth = false;
  s.sim_time_s = 12.5;
  s.wall_time_s = 12.75;
  s.hits = 17;
  s.end_reason = EndReason::kStalled;
  s.time_to_end_s = 11.25;
  s.lateral_rms_m = 0.0123456789123;  // written with 9 significant digits
  s.apex_samples = 4;
  s.apex_height_mean_m = 0.49;
  s.limit_violations = 3;
  s.faults = {{"arm_timeout", 0}, {"tracking_error", 2}};
  s.extra = {{"estimator_accepted", 5000.0},
             {"estimator_restitution", 0.8125},
             {"nan_figure", std::nan("")}};
  s.final_mode = "STOP";
  s.run_mode = "home";
  s.operation_mode = "T1";
  s.interrupted = true;
  return s;
}

TEST(SummaryJson, ReadsBackEveryFieldItWrote) {
  const Summary s = some_summary();
  const Summary r = summary_from_json(to_json(s));
  EXPECT_EQ(r.deployment, "hil");
  EXPECT_FALSE(r.scored_from_truth);
  EXPECT_EQ(r.sim_time_s, 12.5);
  EXPECT_EQ(r.wall_time_s, 12.75);
  EXPECT_EQ(r.hits, 17u);
  EXPECT_EQ(r.end_reason, EndReason::kStalled);
  EXPECT_EQ(r.time_to_end_s, 11.25);
  EXPECT_FALSE(r.dropped);
  EXPECT_EQ(r.time_to_drop_s, -1.0);  // null: never dropped
  EXPECT_EQ(r.lateral_rms_m, 0.0123456789);
  EXPECT_EQ(r.apex_samples, 4u);
  EXPECT_EQ(r.apex_height_mean_m, 0.49);
  EXPECT_EQ(r.limit_violations, 3u);
  EXPECT_EQ(r.faults, s.faults);
  EXPECT_EQ(r.extra.at("estimator_accepted"), 5000.0);
  EXPECT_EQ(r.extra.at("estimator_restitution"), 0.8125);
  EXPECT_EQ(r.extra.count("nan_figure"), 0u);  // written as null: no figure
  EXPECT_EQ(r.final_mode, "STOP");
  EXPECT_EQ(r.run_mode, "home");
  EXPECT_EQ(r.operation_mode, "T1");
  EXPECT_TRUE(r.interrupted);
}

TEST(SummaryJson, WritesNullsWholeNumbersAndTheFieldsInTheReadmeOrder) {
  const std::string text = to_json(some_summary());
  EXPECT_NE(text.find("\"time_to_drop_s\": null"), std::string::npos) << text;
  EXPECT_NE(text.find("\"end_reason\": \"stalled\""), std::string::npos);
  EXPECT_NE(text.find("\"estimator_accepted\": 5000,"), std::string::npos);  // not 5000.0
  EXPECT_NE(text.find("\"nan_figure\": null"), std::string::npos);
  EXPECT_NE(text.find("\"scored_from\": \"estimate\""), std::string::npos);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(j.begin().key(), "deployment");
  EXPECT_EQ((--j.end()).key(), "final_mode");
}

TEST(SummaryJson, NamedFiguresAreStringsAmongTheNumbersByNameAndReadBack) {
  Summary s = some_summary();
  s.extra = {{"a_number", 1.0}, {"c_number", 2.0}};
  s.names = {{"b_name", "SCHED_FIFO"}, {"d_none", ""}};
  const std::string text = to_json(s);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items()) {
    if (key == "a_number" || key == "b_name" || key == "c_number" || key == "d_none") {
      keys.push_back(key);
    }
  }
  EXPECT_EQ(keys, (std::vector<std::string>{"a_number", "b_name", "c_number", "d_none"}));
  EXPECT_EQ(j["b_name"], "SCHED_FIFO");
  EXPECT_TRUE(j["d_none"].is_null());  // no name: null
  const Summary back = summary_from_json(text);
  EXPECT_EQ(back.names, (std::map<std::string, std::string>{{"b_name", "SCHED_FIFO"}}));
  EXPECT_EQ(back.extra.at("c_number"), 2.0);
  EXPECT_EQ(back.extra.count("b_name"), 0U);
}

TEST(SummaryJson, TextThatIsNotASummaryIsRefused) {
  EXPECT_THROW((void)summary_from_json("{\"hits\": 3,"), std::runtime_error);
  EXPECT_THROW((void)summary_from_json("[1, 2]"), std::runtime_error);
  EXPECT_THROW((void)summary_from_json("{\"end_reason\": \"vanished\"}"), std::runtime_error);
}

TEST(SummaryJson, ACampaignReadsTheEpisodeFromTheSummaryAndAnUnreadableOneIsAnError) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "juggler-summary-test";
  std::filesystem::create_directories(dir);
  Summary s = some_summary();
  s.extra["estimator_restitution_online"] = 1.0;
  const std::string good = (dir / "good.json").string(), bad = (dir / "bad.json").string();
  std::ofstream(good) << to_json(s);
  std::ofstream(bad) << "{\"hits\": 3, \"end_reason\": ";  // a write cut short
  const episodes::Episode e{};
  const episodes::EpisodeResult r =
      episodes::read_episode_result(e, common::kExitDropped, good, 0.5);
  EXPECT_EQ(r.end_reason, "stalled");
  EXPECT_EQ(r.hits, 17u);
  EXPECT_EQ(r.time_to_end_s, 11.25);
  EXPECT_EQ(r.apex_mean_m, 0.49);
  EXPECT_NEAR(r.apex_error_m, 0.01, 1e-12);
  EXPECT_TRUE(std::isnan(r.lateral_rms_m));  // no lateral samples
  EXPECT_EQ(r.restitution_estimate, 0.8125);
  const episodes::EpisodeResult b = episodes::read_episode_result(e, common::kExitOk, bad, 0.5);
  EXPECT_EQ(b.end_reason, "error");
  EXPECT_FALSE(b.success);
  EXPECT_TRUE(std::isnan(b.sim_time_s));
  EXPECT_EQ(episodes::read_episode_result(e, common::kExitOk, (dir / "absent.json").string(), 0.5)
                .end_reason,
            "error");
  std::filesystem::remove_all(dir);
}

TEST(SummaryFields, ACounterStructFlattensUnderItsPrefixInItsOwnOrder) {
  fri::FriServerCounters c;
  c.sent = 10;
  c.on_time = 7;
  c.send_errors = 2;
  c.rejected.count(fri::Reject::kWrongSource);
  hal::Figures f;
  hal::append_fields(f, "fri_", c);
  ASSERT_GE(f.size(), 21u);
  EXPECT_EQ(f[0], (std::pair<std::string, double>{"fri_sent", 10.0}));
  EXPECT_EQ(f[2], (std::pair<std::string, double>{"fri_answers_on_time", 7.0}));
  EXPECT_EQ(f[19], (std::pair<std::string, double>{"fri_send_errors", 2.0}));
  EXPECT_EQ(f.size(), 20u + fri::kRejectCount - 1);  // every reason but kNone
  bool wrong_source = false;
  for (const auto& [name, v] : f) {
    if (name == std::string("fri_rejected_") + fri::to_string(fri::Reject::kWrongSource))
      wrong_source = v == 1.0;
  }
  EXPECT_TRUE(wrong_source);
}

TEST(SummaryFields, TheClientsAndTheEstimatorsNamesAreTheSummarysNames) {
  fri::FriClientCounters c;
  c.received = 5;
  c.missed = 1;
  c.faults[0] = 1;
  hal::Figures f;
  hal::append_fields(f, "fri_", c);
  EXPECT_EQ(f[0], (std::pair<std::string, double>{"fri_states_received", 5.0}));
  EXPECT_EQ(f[4], (std::pair<std::string, double>{"fri_answers_missed", 1.0}));
  EXPECT_EQ(f.back().first,
            std::string("fri_fault_") +
                fri::to_string(static_cast<fri::ClientFault>(fri::kClientFaultCount - 1)));
  core::EstimatorCounters e;
  e.accepted = 9;
  e.track_restarts = 2;
  hal::Figures g;
  hal::append_fields(g, "estimator_", e);
  ASSERT_EQ(g.size(), 6u);
  EXPECT_EQ(g.front(), (std::pair<std::string, double>{"estimator_accepted", 9.0}));
  EXPECT_EQ(g.back(), (std::pair<std::string, double>{"estimator_track_restarts", 2.0}));
}

}  // namespace
}  // namespace juggler::app
