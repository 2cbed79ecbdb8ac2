// The replay page's data: run.json round trip, 60 Hz decimation with every impact and mode change
// kept at its exact cycle, telemetry without ground truth, a missing three.js.
#include "juggler/replay/replay.hpp"

#include "deployments.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace juggler::app {
namespace {

namespace fs = std::filesystem;

class Replay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("juggler_replay_test_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    three_ = (dir_ / "three.min.js").string();
    std::ofstream(three_) << "var THREE = {};";
    setenv("JUGGLER_THREE_JS", three_.c_str(), 1);
    scene_ = replay::replay_scene(
        cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", {}, standard_deployments()), 0.001);
  }
  void TearDown() override {
    unsetenv("JUGGLER_THREE_JS");
    fs::remove_all(dir_);
  }

  // 2 s at 1 kHz: impacts at cycles 500 and 1234 (two at once at 1500), mode 2 -> 3
  // (WAITING_FOR_BALL -> JUGGLING) at 301, no track before cycle 10. `names`: as written today
  // (mode and health by name, no estimate as nan; without truth, hil's stamp_s column); else as
  // files were written before issue 15 (the enums' integers, no estimate as zeros).
  void write_csv(bool truth, bool names = true) {
    std::ofstream csv(dir_ / "telemetry.csv");
    csv << "t_s," << (names && !truth ? "stamp_s," : "") << "mode,health,"
        << (truth ? "ball_x,ball_y,ball_z,hits," : "")
        << "est_x,est_y,est_z,q1,q2,q3,q4,q5,q6,q7,faults,est_impacts,obs_x,obs_y,obs_z\n";
    int hits = 0;
    for (int i = 0; i <= 2000; ++i) {
      if (i == 500 || i == 1234) ++hits;
      if (i == 1500) hits += 2;
      const double t = i * 0.001;
      csv << t << ',';
      if (names && !truth) csv << 530.97 + t << ',';
      if (names) {
        csv << (i < 301 ? "WAITING_FOR_BALL" : "JUGGLING") << ','
            << (i < 10 ? "NO_TRACK" : "TRACKING") << ',';
      } else {
        csv << (i < 301 ? 2 : 3) << ',' << (i < 10 ? 0 : 1) << ',';
      }
      if (truth) csv << 0.88 << ',' << 0.0 << ',' << 1.0 - t * 0.1 << ',' << hits << ',';
      if (names && i < 10) {
        csv << "nan,nan,nan,";
      } else if (i < 10) {
        csv << "0,0,0,";
      } else {
        csv << 0.881 << ',' << 0.001 << ',' << 1.0 - t * 0.1 << ',';
      }
      for (int j = 0; j < 7; ++j) csv << 0.1 * j + t << ',';
      csv << (i >= 1800 ? 256 : 0) << ',' << hits << ',';
      if (i % 5 == 0)
        csv << 0.88 << ',' << 0.0 << ',' << 1.0 - t * 0.1 << '\n';
      else
        csv << "nan,nan,nan\n";
    }
  }

  [[nodiscard]] std::string page() const {
    std::ifstream in(dir_ / "replay.html");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // The numbers of the JSON array that follows `key` in the page.
  [[nodiscard]] static std::vector<double> array_after(const std::string& text,
                                                       const std::string& key) {
    std::vector<double> out;
    std::size_t at = text.find(key);
    if (at == std::string::npos) return out;
    at = text.find('[', at) + 1;
    const std::size_t end = text.find(']', at);
    std::stringstream ss(text.substr(at, end - at));
    std::string item;
    while (std::getline(ss, item, ','))
      out.push_back(item == "null" ? std::nan("") : std::stod(item));
    return out;
  }

  fs::path dir_;
  std::string three_;
  replay::ReplayScene scene_;
};

TEST_F(Replay, RunJsonGivesBackTheChainExactly) {
  write_csv(true);
  replay::write_replay(dir_.string(), scene_);
  const replay::ReplayScene back = replay::read_run_json(dir_.string());
  EXPECT_EQ(back.robot.name, scene_.robot.name);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(back.robot.joints[i].origin_xyz_m, scene_.robot.joints[i].origin_xyz_m);
    EXPECT_EQ(back.robot.joints[i].origin_rpy_rad, scene_.robot.joints[i].origin_rpy_rad);
    EXPECT_EQ(back.robot.joints[i].axis, scene_.robot.joints[i].axis);
  }
  EXPECT_TRUE(back.robot.paddle.L7_T_paddle.isApprox(scene_.robot.paddle.L7_T_paddle, 0.0));
  EXPECT_EQ(back.robot.q_home_rad, scene_.robot.q_home_rad);
  EXPECT_EQ(back.center_m, scene_.center_m);
  EXPECT_EQ(back.paddle_home_z_m, scene_.paddle_home_z_m);
  EXPECT_EQ(back.apex_target_z_m, scene_.apex_target_z_m);
  EXPECT_NEAR(scene_.apex_target_z_m - scene_.paddle_home_z_m, 0.02 + 0.5, 1e-12);
  EXPECT_EQ(back.robot_model_file, scene_.robot_model_file);
}

TEST_F(Replay, DecimatesToSixtyHertzAndKeepsEveryEventAtItsCycle) {
  write_csv(true);
  const replay::ReplayStats s = replay::write_replay(dir_.string(), scene_);
  EXPECT_EQ(s.rows, 2001u);
  EXPECT_EQ(s.impacts, 4u);
  EXPECT_EQ(s.observations, 401u);
  EXPECT_TRUE(s.ground_truth);
  const std::string text = page();
  const std::vector<double> t = array_after(text, "\"frames\":{\"t\":");
  ASSERT_GT(t.size(), 100u);
  EXPECT_LE(t.size(), 2u * 60u + 2u + 6u);
  auto has = [&](double v) {
    for (const double x : t)
      if (std::abs(x - v) < 1e-9) return true;
    return false;
  };
  for (const double event : {0.0, 0.301, 0.5, 1.234, 1.5, 1.8, 2.0})
    EXPECT_TRUE(has(event)) << event;
  for (std::size_t i = 1; i < t.size(); ++i) {
    EXPECT_GT(t[i], t[i - 1]);
    EXPECT_LE(t[i] - t[i - 1], 1.0 / 60.0 + 0.001);
  }
  EXPECT_EQ(array_after(text, "\"impact\":"), (std::vector<double>{0.5, 1.234, 1.5, 1.5}));
  EXPECT_NE(text.find("\"mode\":[[0,2],[0.301,3]]"), std::string::npos);
  EXPECT_NE(text.find("\"fault\":[[1.8,256]]"), std::string::npos);
  EXPECT_NE(text.find("\"impact_counter\":\"hits\""), std::string::npos);
  // No estimate while the estimator has no track (NO_TRACK).
  const std::vector<double> est = array_after(text, "\"est\":");
  EXPECT_TRUE(std::isnan(est[0]));
  EXPECT_GT(text.find("</script", text.find("const REPLAY")), text.find("\"impact\":["));
}

TEST_F(Replay, ReadsTheIntegerModesAndZeroEstimatesOfOlderFiles) {
  write_csv(true, false);
  const replay::ReplayStats s = replay::write_replay(dir_.string(), scene_);
  EXPECT_EQ(s.impacts, 4u);
  const std::string text = page();
  EXPECT_NE(text.find("\"mode\":[[0,2],[0.301,3]]"), std::string::npos);
  const std::vector<double> est = array_after(text, "\"est\":");
  EXPECT_TRUE(std::isnan(est[0]));  // health 0: no track, whatever the columns hold
}

TEST_F(Replay, WithoutGroundTruthTheBallIsTheEstimate) {
  write_csv(false);
  const replay::ReplayStats s = replay::write_replay(dir_.string(), scene_);
  EXPECT_FALSE(s.ground_truth);
  EXPECT_EQ(s.impacts, 4u);  // from the estimator's counter
  const std::string text = page();
  EXPECT_NE(text.find("\"ball\":null"), std::string::npos);
  EXPECT_NE(text.find("\"ground_truth\":false"), std::string::npos);
  EXPECT_NE(text.find("\"impact_counter\":\"est_impacts\""), std::string::npos);
  // Named modes behind hil's stamp_s column; times from the run's start (t_s).
  EXPECT_NE(text.find("\"mode\":[[0,2],[0.301,3]]"), std::string::npos);
}

TEST_F(Replay, MissingThreeJsIsOneLineAndRunJsonIsStillWritten) {
  write_csv(true);
  setenv("JUGGLER_THREE_JS", (dir_ / "absent.js").c_str(), 1);
  try {
    replay::write_replay(dir_.string(), scene_);
    FAIL() << "no error";
  } catch (const replay::ReplayError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("libjs-three"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  EXPECT_TRUE(fs::exists(dir_ / "run.json"));
  EXPECT_FALSE(fs::exists(dir_ / "replay.html"));
}

}  // namespace
}  // namespace juggler::app
