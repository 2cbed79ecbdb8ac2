// The ball's learners on synthetic flights, without the filter: what they measure from a bounce
// and a flight whose truth is known, and when their estimates go online.
#include "juggler/core/learners.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace juggler::core {
namespace {

constexpr double kG = 9.81;
constexpr hal::Nanos kMs = 1'000'000;

/// The ball's true flight from `x0` at time `t0`, sampled every `dt_ms` with `flight_step`.
struct SyntheticFlight {
  BallState x;
  hal::Nanos t;
  double k;
  void advance(hal::Nanos dt) {
    double left = hal::to_seconds(dt);
    while (left > 1e-12) {
      const double h = std::min(0.001, left);
      x = flight_step(x, h, kG, k);
      left -= h;
    }
    t += dt;
  }
};

BallState ball(double z, double vz) {
  BallState x = BallState::Zero();
  x[2] = z;
  x[5] = vz;
  return x;
}

TEST(RestitutionLearner, MeasuresEachBounceAndGoesOnlineAfterThree) {
  EstimatorParams p;
  p.restitution = 0.85;  // the prior
  p.drag_per_m = 0.0;
  RestitutionLearner learner(p);
  EXPECT_DOUBLE_EQ(learner.estimate().value, 0.85);
  const double e_true[4] = {0.70, 0.72, 0.68, 0.71};
  hal::Nanos t0 = 1'000 * kMs;
  for (int b = 0; b < 4; ++b) {
    PredictedImpact impact;
    impact.t = t0;
    impact.v_in_mps = Vec3(0.0, 0.0, -3.0);
    impact.normal = Vec3::UnitZ();
    learner.on_impact(impact);
    SyntheticFlight f{ball(0.2, 3.0 * e_true[b]), t0, 0.0};
    // Fused samples every 5 ms until the ball falls again.
    for (int i = 0; i < 120; ++i) {
      f.advance(5 * kMs);
      learner.on_fused(f.t, f.x, kG, 0.0);
    }
    EXPECT_EQ(learner.counters().measured, static_cast<std::uint32_t>(b + 1)) << "bounce " << b;
    EXPECT_NEAR(learner.estimate().last, e_true[b], 1e-9);
    EXPECT_EQ(learner.estimate().online, b >= 2);
    t0 += 1'000 * kMs;
  }
  // The median of 0.70, 0.72, 0.68, 0.71: the mean of the two middle ones.
  EXPECT_NEAR(learner.estimate().value, 0.705, 1e-9);
}

TEST(RestitutionLearner, RejectsOutOfBoundsAndSlowBouncesAndForgetsOnCancel) {
  EstimatorParams p;
  RestitutionLearner learner(p);
  auto bounce = [&](double v_in, double v_out, bool cancel) {
    PredictedImpact impact;
    impact.t = 0;
    impact.v_in_mps = Vec3(0.0, 0.0, v_in);
    learner.on_impact(impact);
    if (cancel) learner.cancel();
    SyntheticFlight f{ball(0.2, v_out), 0, 0.0};
    for (int i = 0; i < 200; ++i) {
      f.advance(5 * kMs);
      learner.on_fused(f.t, f.x, kG, 0.0);
    }
  };
  bounce(-3.0, 3.3, false);  // e 1.1: beyond restitution_max
  EXPECT_EQ(learner.counters().rejected, 1u);
  bounce(-0.3, 0.2, false);  // approached at under 0.5 m/s: not measured
  bounce(-3.0, 2.1, true);   // the track was lost meanwhile
  EXPECT_EQ(learner.counters().measured, 0u);
  EXPECT_FALSE(learner.estimate().online);
}

TEST(DragLearner, FitsTheDragOfFlightsBetweenImpactsAndGoesOnlineAfterThree) {
  for (const double k_true : {0.0, 0.017, 0.131}) {
    SCOPED_TRACE(k_true);
    EstimatorParams p;
    p.drag_per_m = 0.05;  // the prior, deliberately off
    DragLearner learner(p);
    hal::Nanos t = 0;
    for (int flight = 0; flight < 4; ++flight) {
      learner.on_impact(t);
      SyntheticFlight f{ball(0.2, 3.2), t, k_true};
      // Samples every 10 ms (1 mm sigma, noise-free here) until just before the ball is back.
      while (true) {
        f.advance(10 * kMs);
        if (f.x[2] < 0.2) break;
        learner.on_fused(f.t, f.x, f.x[2], 0.001, kG);
      }
      t = f.t;  // the next contact
    }
    learner.on_impact(t);
    SyntheticFlight after{ball(0.2, 3.2), t, k_true};
    after.advance(20 * kMs);
    learner.on_fused(after.t, after.x, after.x[2], 0.001, kG);  // passes the contact: fitted
    EXPECT_EQ(learner.counters().measured, 4u);
    EXPECT_EQ(learner.counters().flights_skipped, 0u);
    EXPECT_TRUE(learner.estimate().online);
    EXPECT_NEAR(learner.estimate().value_per_m, k_true, 2e-3);
    EXPECT_NEAR(learner.estimate().last_per_m, k_true, 2e-3);
  }
}

TEST(DragLearner, SkipsShortAndDroppedFlightsAndKeepsThePrior) {
  EstimatorParams p;
  p.drag_per_m = 0.05;
  DragLearner learner(p);
  learner.on_impact(0);
  SyntheticFlight f{ball(0.2, 1.0), 0, 0.02};  // a 0.2 s hop: too short to fit
  for (int i = 0; i < 19; ++i) {
    f.advance(10 * kMs);
    learner.on_fused(f.t, f.x, f.x[2], 0.001, kG);
  }
  learner.on_impact(f.t);
  f.advance(20 * kMs);
  learner.on_fused(f.t, f.x, f.x[2], 0.001, kG);
  EXPECT_EQ(learner.counters().flights_skipped, 1u);
  learner.drop();  // the flight that had just started: the track was lost
  EXPECT_EQ(learner.counters().flights_skipped, 2u);
  EXPECT_EQ(learner.counters().measured, 0u);
  EXPECT_DOUBLE_EQ(learner.estimate().value_per_m, 0.05);
  EXPECT_FALSE(learner.estimate().online);
}

}  // namespace
}  // namespace juggler::core
