#include <gtest/gtest.h>

#include "juggler/core/supervisor.hpp"

namespace juggler::core {
namespace {

constexpr double kDt = 0.001;

SupervisorInputs ready() {
  SupervisorInputs in;
  in.commanding_active = true;
  in.at_home = true;
  in.dt_s = kDt;
  return in;
}

TEST(Supervisor, WalksFromConnectingToJuggling) {
  Supervisor s;
  SupervisorInputs in;
  in.dt_s = kDt;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kConnecting);
  in.commanding_active = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kHoming);
  in.at_home = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kWaitingForBall);
  in.ball_tracked = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kWaitingForBall);  // tracked but not in play
  in.ball_in_play = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kJuggling);
}

TEST(Supervisor, DeclaresBallLostAfterTheTimeoutAndGoesHome) {
  Supervisor s;
  SupervisorInputs in = ready();
  in.ball_tracked = in.ball_in_play = true;
  for (int k = 0; k < 3; ++k) (void)s.update(in, 0.5, 0.25);
  ASSERT_EQ(s.mode(), Mode::kJuggling);
  in.ball_tracked = false;
  int cycles = 0;
  while (s.update(in, 0.5, 0.25) == Mode::kJuggling) ++cycles;
  EXPECT_EQ(s.mode(), Mode::kBallLost);
  EXPECT_NEAR(cycles * kDt, 0.25, 2 * kDt);
  EXPECT_EQ(s.balls_lost(), 1u);
  in.at_home = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kWaitingForBall);
}

TEST(Supervisor, DropEndsJugglingAtOnce) {
  Supervisor s;
  SupervisorInputs in = ready();
  in.ball_tracked = in.ball_in_play = true;
  for (int k = 0; k < 3; ++k) (void)s.update(in, 0.5, 0.25);
  in.ball_dropped = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kBallLost);
}

TEST(Supervisor, FaultLatchesHoldsThenStops) {
  Supervisor s;
  SupervisorInputs in = ready();
  in.ball_tracked = in.ball_in_play = true;
  for (int k = 0; k < 3; ++k) (void)s.update(in, 0.5, 0.25);
  s.raise(Fault::kTrackingError);
  s.raise(Fault::kTrackingError);
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kHold);
  EXPECT_EQ(s.faults().count[static_cast<std::size_t>(Fault::kTrackingError)], 2u);
  EXPECT_TRUE(s.faults().has(Fault::kTrackingError));
  // Still moving: stays in HOLD however long.
  for (int k = 0; k < 1000; ++k) EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kHold);
  in.at_rest = true;
  EXPECT_EQ(s.update(in, 0.5, 0.25), Mode::kStop);
  // STOP is final, whatever the inputs say.
  EXPECT_EQ(s.update(ready(), 0.5, 0.25), Mode::kStop);
  EXPECT_TRUE(s.faults().any());
}

TEST(Supervisor, HoldLastsAtLeastItsDuration) {
  Supervisor s;
  SupervisorInputs in = ready();
  in.at_rest = true;
  s.raise(Fault::kArmTimeout);
  int cycles = 0;
  while (s.update(in, 0.5, 0.25) == Mode::kHold) ++cycles;
  EXPECT_EQ(s.mode(), Mode::kStop);
  EXPECT_NEAR(cycles * kDt, 0.5, 2 * kDt);
}

}  // namespace
TEST(Supervisor, TheBringUpModesWalkTheirOwnPaths) {
  SupervisorInputs in;
  in.dt_s = 0.001;
  Supervisor hold;
  hold.reset(RunMode::kHold);
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kConnecting);
  in.commanding_active = true;
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kStanding);
  in.at_home = true;
  in.ball_tracked = in.ball_in_play = true;
  EXPECT_EQ(hold.update(in, 0.5, 0.25), Mode::kStanding);  // never homes, never juggles

  Supervisor home;
  home.reset(RunMode::kHome);
  in.at_home = false;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kHoming);
  in.at_home = true;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kAtHome);
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kAtHome);  // never waits for a ball
  home.request_end();
  in.at_rest = true;
  EXPECT_EQ(home.update(in, 0.5, 0.25), Mode::kHold);
}

}  // namespace juggler::core
