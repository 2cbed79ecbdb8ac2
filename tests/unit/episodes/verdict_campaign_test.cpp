// The juggling verdict (MetricsRecorder: drop, carry, stall) on synthetic cycles, and the
// campaign's pieces: strict campaign files, deterministic draws, the table round trip, Wilson.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "juggler/episodes/draws.hpp"
#include "juggler/episodes/pool.hpp"
#include "juggler/episodes/resume.hpp"
#include "juggler/episodes/spec.hpp"
#include "juggler/episodes/stats.hpp"
#include "juggler/episodes/table.hpp"
#include "metrics.hpp"
#include "shipped_model.hpp"

namespace juggler::app {
namespace {

constexpr double kHome_m = 0.2;
constexpr double kPeriod_s = 0.001;

MetricsRecorder recorder() {
  return MetricsRecorder(testing::shipped_model("iiwa7"), kPeriod_s, 0.88, 0.0, kHome_m, 10.0, 1000,
                         0.5);
}

// Bounces of apex `apex_m` above the home height every 2 sqrt(2 h / g), from t0 to t1; returns
// the end reason as soon as the recorder reports an end.
EndReason bounce(MetricsRecorder& m, double t0_s, double t1_s, double apex_m, double launch_z_m,
                 std::uint64_t& hits) {
  const double g = 9.81;
  const double rise = apex_m + kHome_m - launch_z_m;
  const double flight_s = 2.0 * std::sqrt(2.0 * rise / g);
  double t_hit = t0_s;
  for (double t = t0_s; t < t1_s; t += kPeriod_s) {
    MetricSample s;
    s.t_s = t;
    if (t >= t_hit) {
      ++hits;
      t_hit += flight_s;
    }
    const double tau = t - (t_hit - flight_s);
    s.ball_m = core::Vec3(0.88, 0.0, launch_z_m + g * flight_s / 2.0 * tau - 0.5 * g * tau * tau);
    s.hits = hits;
    s.in_contact = tau < 0.0015;
    if (m.add(s)) return m.end_reason();
  }
  return EndReason::kNone;
}

TEST(Verdict, RegularBouncesAreJuggling) {
  MetricsRecorder m = recorder();
  std::uint64_t hits = 0;
  EXPECT_EQ(bounce(m, 0.0, 30.0, 0.45, kHome_m, hits), EndReason::kNone);
  const Summary s = m.finish(1.0);
  EXPECT_EQ(s.end_reason, EndReason::kNone);
  EXPECT_GT(s.min_flight_rise_m, 0.4);
  EXPECT_LT(s.max_contact_s, kMaxContact_s);
}

TEST(Verdict, ADribbleOnARaisedPaddleAfterTheSettleTimeStalls) {
  MetricsRecorder m = recorder();
  std::uint64_t hits = 0;
  ASSERT_EQ(bounce(m, 0.0, 9.0, 0.45, kHome_m, hits), EndReason::kNone);
  // The paddle has risen 0.4 m and the ball bounces 16 ms apart on it: its peaks are 0.4 m above
  // home, but each flight rises 0.3 mm.
  const EndReason r = bounce(m, 9.0, 20.0, 0.4003, kHome_m + 0.4, hits);
  EXPECT_EQ(r, EndReason::kStalled);
  const Summary s = m.finish(1.0);
  EXPECT_GE(s.time_to_end_s, 10.0);
  EXPECT_LT(s.time_to_end_s, 10.1);
  EXPECT_FALSE(s.dropped);
  EXPECT_NE(to_json(s).find("\"end_reason\": \"stalled\""), std::string::npos);
}

TEST(Verdict, ABallRestingOnThePaddleIsCarriedEvenBeforeTheSettleTime) {
  MetricsRecorder m = recorder();
  std::uint64_t hits = 0;
  ASSERT_EQ(bounce(m, 0.0, 2.0, 0.45, kHome_m, hits), EndReason::kNone);
  EndReason r = EndReason::kNone;
  const std::uint64_t h = hits + 1;
  for (double t = 2.0; t < 3.0 && r == EndReason::kNone; t += kPeriod_s) {
    MetricSample s;
    s.t_s = t;
    s.ball_m = core::Vec3(0.88, 0.0, 0.67);
    s.hits = h;
    s.in_contact = true;
    if (m.add(s)) r = m.end_reason();
  }
  EXPECT_EQ(r, EndReason::kCarried);
  const Summary s = m.finish(1.0);
  EXPECT_NEAR(s.time_to_end_s, 2.0 + kMaxContact_s, 2e-3);
  EXPECT_NE(to_text(s).find("CARRIED"), std::string::npos);
}

TEST(Verdict, ADropIsStillADrop) {
  MetricsRecorder m = recorder();
  MetricSample s;
  s.t_s = 1.0;
  s.ball_m = core::Vec3(0.88, 0.0, kHome_m - 0.6);
  EXPECT_TRUE(m.add(s));
  const Summary sum = m.finish(1.0);
  EXPECT_EQ(sum.end_reason, EndReason::kDropped);
  EXPECT_TRUE(sum.dropped);
  EXPECT_DOUBLE_EQ(sum.time_to_drop_s, 1.0);
}

std::string write_campaign(const std::string& name, const std::string& body) {
  const auto dir = std::filesystem::temp_directory_path() / "juggler_campaign_unit";
  std::filesystem::create_directories(dir);
  const std::string file = (dir / name).string();
  std::ofstream(file) << body;
  return file;
}

// Without ground truth the measured joint speed is the FRI positions differentiated. A cycle
// that took the newer of two queued states (a missed period) must read the arm's speed, not
// twice it, and a cycle that got the same state again must not read a stop.
TEST(MeasuredJointSpeed, DifferentiatesOverTheStatesOwnStamps) {
  constexpr std::int64_t kPeriodNs = 1'000'000;
  StampedJointSpeed speed(1e-3);
  const core::Vec7 v = (core::Vec7() << 1.0, -0.5, 0.25, 2.0, 0.0, -1.5, 0.75).finished();
  auto q_at = [&](std::int64_t stamp_ns) {
    return core::Vec7(v * (1e-9 * static_cast<double>(stamp_ns)));
  };
  EXPECT_TRUE(speed.update(0, q_at(0)).isZero()) << "one state: no speed yet";
  EXPECT_TRUE(speed.update(kPeriodNs, q_at(kPeriodNs)).isApprox(v, 1e-9));
  // One period missed: the next state is two periods on.
  EXPECT_TRUE(speed.update(3 * kPeriodNs, q_at(3 * kPeriodNs)).isApprox(v, 1e-9))
      << speed.update(3 * kPeriodNs, q_at(3 * kPeriodNs)).transpose();
  // The same state in the next cycle (none arrived): the speed stays.
  EXPECT_TRUE(speed.update(3 * kPeriodNs, q_at(3 * kPeriodNs)).isApprox(v, 1e-9));
  // A new motion after that.
  const core::Vec7 q4 = q_at(3 * kPeriodNs) + core::Vec7::Constant(2e-3);
  EXPECT_TRUE(speed.update(4 * kPeriodNs, q4).isApprox(core::Vec7::Constant(2.0), 1e-9));
}

TEST(Campaign, ShippedCampaignFilesLoad) {
  for (const char* name : {"paper-starts", "realistic-sensing", "unknown-ball", "hard"}) {
    const episodes::CampaignSpec spec = episodes::load_campaign(std::string(JUGGLER_SOURCE_DIR) +
                                                                "/cfg/campaigns/" + name + ".yaml");
    EXPECT_EQ(spec.name, name);
    EXPECT_EQ(spec.episodes, 200u);
    EXPECT_TRUE(std::filesystem::exists(spec.config_file)) << spec.config_file;
  }
}

TEST(Campaign, EveryShippedCampaignFileLoads) {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(
           std::string(JUGGLER_SOURCE_DIR) + "/cfg/campaigns")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW((void)episodes::load_campaign(entry.path().string())) << entry.path();
    ++files;
  }
  EXPECT_GE(files, 10u);
}

TEST(Campaign, UnknownKeyAndBadRangeFailWithFileAndLine) {
  const std::string f1 = write_campaign("bad1.yaml",
                                        "name: x\nconfig: sim.yaml\nepisodes: 3\nseed: 1\n"
                                        "draw:\n  start_radius: [0, 1]\n");
  try {
    (void)episodes::load_campaign(f1);
    FAIL() << "accepted an unknown key";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(f1 + ":6: draw.start_radius"), std::string::npos)
        << e.what();
  }
  const std::string f2 = write_campaign("bad2.yaml",
                                        "name: x\nconfig: sim.yaml\nepisodes: 3\nseed: 1\n"
                                        "draw:\n  restitution: [0.9, 0.5]\n");
  try {
    (void)episodes::load_campaign(f2);
    FAIL() << "accepted lo > hi";
  } catch (const cfg::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(f2 + ":6: draw.restitution"), std::string::npos)
        << e.what();
  }
}

// A `set:` entry that writes what a draw writes is refused at its line, whatever the spelling:
// the key itself, a section holding it, or the seed (each episode's is drawn).
TEST(Campaign, ASetOfADrawnKeyIsRefusedAtItsLine) {
  const std::string head =
      "name: x\nconfig: sim.yaml\nepisodes: 3\nseed: 1\nset:\n  - law.mode=paper\n";
  const std::string draw = "draw:\n  restitution: [0.5, 0.9]\n  start_radius_m: [0.0, 0.1]\n";
  const struct {
    const char* file;
    const char* set;
    const char* message;
  } cases[] = {
      {"set_same.yaml", "sim.ball.restitution=0.5",
       "set[1]: expected a key the episodes do not draw, got sim.ball.restitution=0.5 (draw: sets "
       "sim.ball.restitution per episode; drop one of the two)"},
      {"set_section.yaml", "'sim.ball={restitution: 0.5}'",
       "set[1]: expected a key the episodes do not draw, got sim.ball={restitution: 0.5} (draw: "
       "sets "
       "sim.ball.start_position per episode"},
      {"set_seed.yaml", "seed=3",
       "set[1]: expected a key the episodes do not draw, got seed=3 (each episode's seed is drawn "
       "from the campaign's `seed`)"},
  };
  for (const auto& c : cases) {
    const std::string file = write_campaign(c.file, head + "  - " + c.set + "\n" + draw);
    try {
      (void)episodes::load_campaign(file);
      ADD_FAILURE() << "accepted set: " << c.set;
    } catch (const cfg::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(file + ":7: " + c.message), std::string::npos)
          << e.what();
    }
  }
  // A key no draw writes stays allowed, also beside a drawn one in the same section.
  const episodes::CampaignSpec ok = episodes::load_campaign(
      write_campaign("set_ok.yaml", head + "  - sim.ball.mass_kg=0.1\n" + draw));
  EXPECT_EQ(ok.sets, (std::vector<std::string>{"law.mode=paper", "sim.ball.mass_kg=0.1"}));
}

// What `juggler campaign` validates before running is what each episode's command line runs:
// the same overrides in the same order (the draws, then `set:`), each key written once.
TEST(Campaign, EpisodeCommandRunsTheOverridesTheCheckValidated) {
  const episodes::CampaignSpec spec = episodes::load_campaign(
      write_campaign("set_order.yaml",
                     "name: x\nconfig: sim.yaml\nepisodes: 3\nseed: 1\n"
                     "set:\n  - sim.ball.mass_kg=0.1\n  - law.mode=paper\n"
                     "draw:\n  restitution: [0.5, 0.9]\n  camera_noise_m: 0.001\n"));
  const episodes::Episode e = episodes::draw_episode(spec, 2, 0.88, 0.0);
  ASSERT_EQ(e.sets.size(), 2u);
  const std::vector<std::string> checked = episodes::episode_overrides(e, spec.sets);
  EXPECT_EQ(checked, (std::vector<std::string>{"sim.ball.restitution=" + e.sets[0].second,
                                               "sim.camera.noise_m=0.001", "sim.ball.mass_kg=0.1",
                                               "law.mode=paper"}));
  const std::vector<std::string> argv =
      episodes::episode_argv("juggler", spec.config_file, 3.0, e, spec.sets, "");
  std::vector<std::string> run;
  for (std::size_t i = 0; i + 1 < argv.size(); ++i) {
    if (argv[i] == "--set") run.push_back(argv[i + 1]);
  }
  EXPECT_EQ(run, checked);
  std::set<std::string> keys;
  for (const std::string& kv : run)
    EXPECT_TRUE(keys.insert(kv.substr(0, kv.find('='))).second) << kv;
}

TEST(Campaign, DrawsDependOnSeedAndIndexOnlyAndStayInRange) {
  const episodes::CampaignSpec spec =
      episodes::load_campaign(std::string(JUGGLER_SOURCE_DIR) + "/cfg/campaigns/hard.yaml");
  for (std::uint64_t i = 0; i < 50; ++i) {
    const episodes::Episode a = episodes::draw_episode(spec, i, 0.88, 0.0);
    const episodes::Episode b = episodes::draw_episode(spec, i, 0.88, 0.0);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.sets, b.sets);
    for (const auto& [k, v] : a.sets) {
      if (k == "sim.ball.restitution") {
        EXPECT_GE(std::stod(v), 0.55);
        EXPECT_LE(std::stod(v), 0.95);
      }
    }
  }
  EXPECT_NE(episodes::draw_episode(spec, 0, 0.88, 0.0).sets,
            episodes::draw_episode(spec, 1, 0.88, 0.0).sets);
}

TEST(Campaign, TableRoundTripsByteForByte) {
  episodes::EpisodeResult r;
  r.episode.index = 3;
  r.episode.seed = 12345;
  r.episode.sets = {{"sim.ball.start_position", "[1,0.1,1]"}, {"sim.ball.restitution", "0.7"}};
  r.exit_status = 1;
  r.end_reason = "carried";
  r.sim_time_s = 4.5;
  r.time_to_end_s = 4.5;
  r.hits = 7;
  r.lateral_rms_m = std::nan("");
  r.apex_mean_m = std::nan("");
  r.apex_error_m = std::nan("");
  r.command = "juggler --config sim.yaml --set 'sim.ball.start_position=[1,0.1,1]'";
  const std::string text = episodes::episodes_csv({r});
  EXPECT_EQ(episodes::episodes_csv(episodes::parse_episodes_csv(text, "t.csv")), text);
}

TEST(Campaign, WilsonIntervalMatchesHandComputedValues) {
  double lo = 0.0, hi = 0.0;
  episodes::wilson_interval(198, 200, 1.96, lo, hi);  // p = 0.99
  EXPECT_NEAR(lo, 0.9643, 1e-3);
  EXPECT_NEAR(hi, 0.9973, 1e-3);
  episodes::wilson_interval(0, 10, 1.96, lo, hi);
  EXPECT_NEAR(lo, 0.0, 1e-12);
  EXPECT_NEAR(hi, 0.2775, 1e-3);
}

// Issue 19, reach: the summary counts a draw refused as unreachable apart from the law's
// failures, and splits the starts by their distance from the base axis against the reach.
TEST(Campaign, SummarySplitsByReachAndLeavesUnreachableDrawsOutOfTheRate) {
  auto row = [](double x, bool ok, const char* reason) {
    episodes::EpisodeResult r;
    r.episode.sets = {{"sim.ball.start_position", "[" + std::to_string(x) + ", 0.1, 1]"}};
    r.success = ok;
    r.end_reason = reason;
    r.time_to_end_s = 60.0;
    return r;
  };
  const std::vector<episodes::EpisodeResult> rows = {
      row(0.9, true, "none"),         row(1.0, true, "none"),     row(1.05, false, "dropped"),
      row(1.15, true, "none"),        row(1.2, false, "dropped"), row(1.35, false, "unreachable"),
      row(1.37, false, "unreachable")};
  EXPECT_NEAR(episodes::start_distance_m(rows[0].episode), std::hypot(0.9, 0.1), 1e-6);
  const std::string md = episodes::campaign_summary_md("t", 0.5, rows, {1.116, 1.291});
  // Headline: 3 of the 5 not refused; all 7 beside it.
  EXPECT_NE(md.find("Success (juggling to the end): 3 of 5 = 60.0 %"), std::string::npos) << md;
  EXPECT_NE(md.find("2 predicted to land beyond the paddle rim's reach"), std::string::npos);
  EXPECT_NE(md.find("over all 3 of 7"), std::string::npos);
  EXPECT_NE(md.find("| inside the paddle centre's reach: 0-1.116 m | 3 | 2 of 3 = 66.7 %"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| beyond it, within the rim's: 1.116-1.291 m | 2 | 1 of 2 = 50.0 %"),
            std::string::npos);
  EXPECT_NE(md.find("| beyond the rim's reach: 1.291 m and over | 2 | - | 2 |"), std::string::npos);
  EXPECT_NE(md.find("Success over the starts inside the centre's reach: 2 of 3"),
            std::string::npos);
  // The worst episodes are the law's: no unreachable draw among them.
  EXPECT_EQ(md.find("| 0 | unreachable"), std::string::npos);
  // Without a reach (or without drawn starts) no split.
  EXPECT_EQ(episodes::campaign_summary_md("t", 0.5, rows).find("By the start's distance"),
            std::string::npos);
}

}  // namespace
}  // namespace juggler::app
