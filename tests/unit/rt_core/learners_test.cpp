// The ball's learners on synthetic flights, without the filter: what they measure from a bounce
// and a flight whose truth is known, and when their estimates go online.
#include "juggler/core/learners.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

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

// --- radius ----------------------------------------------------------------------------------

/// A ball juggled on a face-up paddle: every bounce meets the face (moving up at the speed that
/// sends the ball back up at 3 m/s) with the ball's centre `radius_m` above it. The loop runs at
/// 1 kHz, feeding the learner the paddle every cycle, the camera's samples (rate, noise,
/// dropouts, gross outliers) after its latency, and each impact as a filter would predict it
/// for a ball of the prior's radius (later than the true contact for a bigger ball).
struct JuggledBall {
  double radius_m = 0.033;
  double prior_m = 0.02;
  double restitution = 0.8;
  double k_per_m = 0.017;
  double rate_hz = 100.0;
  double noise_m = 0.0;
  double dropout = 0.0;
  int outlier_every = 0;  // every n-th sample 40 mm off (0: none)
  hal::Nanos latency = 20 * kMs;

  struct Bounce {
    hal::Nanos t;  // the true contact
    double u_mps;  // the face's upward speed
  };

  // Runs `bounces` bounces into `learner`; returns the true contacts.
  std::vector<Bounce> run(RadiusLearner& learner, int bounces, unsigned seed) const {
    constexpr double kFaceZ = 0.2;  // the face's height at each contact
    constexpr double kVout = 3.0;
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    // The true flight, bounce after bounce, on a 1 ms grid.
    std::vector<Bounce> contacts;
    std::vector<BallState> truth;
    BallState x = BallState::Zero();
    x << 0.88, 0.0, kFaceZ + radius_m, 0.04, -0.02, kVout;
    double vz_in = -kVout;   // as if the ball had come down at 3 m/s
    hal::Nanos contact = 0;  // the contact's exact time (between two grid points)
    for (int b = 0; b < bounces + 1; ++b) {
      const double u = (x[5] + restitution * vz_in) / (1.0 + restitution);
      contacts.push_back({contact, u});
      while (true) {
        truth.push_back(x);
        const BallState next = flight_step(x, 0.001, kG, k_per_m);
        if (next[2] > kFaceZ + radius_m || next[5] > 0.0) {
          x = next;
          continue;
        }
        // The contact inside this step, by bisection; the ball leaves from there.
        double lo = 0.0, hi = 0.001;
        for (int i = 0; i < 60; ++i) {
          const double mid = 0.5 * (lo + hi);
          (flight_step(x, mid, kG, k_per_m)[2] > kFaceZ + radius_m ? lo : hi) = mid;
        }
        BallState at = flight_step(x, hi, kG, k_per_m);
        contact = static_cast<hal::Nanos>(truth.size() - 1) * kMs +
                  static_cast<hal::Nanos>(std::llround(hi * 1e9));
        vz_in = at[5];
        at[2] = kFaceZ + radius_m;
        at[5] = kVout;  // the paddle's stroke sends it back up at 3 m/s
        x = flight_step(at, 0.001 - hi, kG, k_per_m);
        break;
      }
    }
    const hal::Nanos end = static_cast<hal::Nanos>(truth.size()) * kMs;
    auto face_z = [&](hal::Nanos t) {  // the face near the nearest contact, moving at its u
      const Bounce* best = &contacts.front();
      for (const Bounce& c : contacts) {
        if (std::abs(c.t - t) < std::abs(best->t - t)) best = &c;
      }
      return kFaceZ + best->u_mps * hal::to_seconds(t - best->t);
    };
    auto face_v = [&](hal::Nanos t) {
      const Bounce* best = &contacts.front();
      for (const Bounce& c : contacts) {
        if (std::abs(c.t - t) < std::abs(best->t - t)) best = &c;
      }
      return best->u_mps;
    };
    const hal::Nanos frame = static_cast<hal::Nanos>(1e9 / rate_hz);
    hal::Nanos next_capture = 3 * kMs;
    std::size_t next_contact = 1;  // the first contact starts the run
    int sample = 0;
    struct Pending {
      hal::Nanos t;
      Vec3 p;
    };
    std::vector<Pending> in_flight;  // captured, not yet delivered
    for (hal::Nanos now = 0; now < end; now += kMs) {
      learner.on_paddle(now, Vec3(0.88, 0.0, face_z(now)), Vec3::UnitZ(),
                        Vec3(0.0, 0.0, face_v(now)));
      while (next_capture <= now) {
        const std::size_t i = static_cast<std::size_t>(next_capture / kMs);
        const bool dropped = uniform(rng) < dropout;
        ++sample;
        if (!dropped && i < truth.size()) {
          Vec3 p = truth[i].head<3>() + noise_m * Vec3(noise(rng), noise(rng), noise(rng));
          if (outlier_every > 0 && sample % outlier_every == 0) p.z() += 0.04;
          in_flight.push_back({next_capture, p});
        }
        next_capture += frame;
      }
      std::size_t delivered = 0;
      for (const Pending& s : in_flight) {
        if (s.t + latency > now) break;
        learner.on_fused(s.t, s.p, std::max(noise_m, 2e-4), kG, k_per_m);
        ++delivered;
      }
      in_flight.erase(in_flight.begin(),
                      in_flight.begin() + static_cast<std::ptrdiff_t>(delivered));
      // The impact as predicted for a ball of the prior's radius: its centre reaches the face
      // plus the prior (for a bigger ball, after the true contact), seen once `now` passes it.
      if (next_contact < contacts.size()) {
        const Bounce& c = contacts[next_contact];
        const double v_rel = 3.0 + c.u_mps;
        const hal::Nanos t_pred = c.t + static_cast<hal::Nanos>((radius_m - prior_m) / v_rel * 1e9);
        if (now >= t_pred) {
          learner.on_impact(t_pred, kG, k_per_m);
          ++next_contact;
        }
      }
    }
    return contacts;
  }
};

TEST(RadiusLearner, RecoversTheRadiusOfABallUnlikeThePriorAndGoesOnlineAfterThree) {
  for (const double r_true : {0.02, 0.033, 0.05}) {
    SCOPED_TRACE(r_true);
    EstimatorParams p;
    p.ball_radius_m = 0.02;  // the prior
    RadiusLearner learner(p);
    EXPECT_DOUBLE_EQ(learner.estimate().value_m, 0.02);
    JuggledBall ball;
    ball.radius_m = r_true;
    ball.run(learner, 2, 1);
    EXPECT_EQ(learner.counters().measured, 2u);
    EXPECT_FALSE(learner.estimate().online);
    EXPECT_DOUBLE_EQ(learner.estimate().value_m, 0.02);
    ball.run(learner, 6, 1);
    EXPECT_EQ(learner.counters().bounces_skipped, 1u);  // the run's end: no outgoing flight
    EXPECT_EQ(learner.counters().rejected, 0u);
    EXPECT_GE(learner.counters().measured, 7u);
    EXPECT_TRUE(learner.estimate().online);
    // Noise-free, the drag known: the flights' fits meet within a few micrometres of the truth.
    EXPECT_NEAR(learner.estimate().value_m, r_true, 1e-4);
    EXPECT_NEAR(learner.estimate().last_m, r_true, 1e-4);
  }
}

TEST(RadiusLearner, NoisyCamerasAndOutliersMoveTheEstimateLittle) {
  struct Camera {
    double rate_hz, noise_m, dropout;
    int outlier_every;
    double tolerance_m;
  };
  // The default camera, realistic-sensing's worst corner (60 Hz, 5 mm, 5 % dropouts), and a
  // camera with a gross outlier in every 9 samples.
  for (const Camera& c :
       {Camera{200.0, 0.0015, 0.01, 0, 0.0007}, Camera{60.0, 0.005, 0.05, 0, 0.002},
        Camera{100.0, 0.0015, 0.0, 9, 0.001}}) {
    SCOPED_TRACE(c.rate_hz);
    EstimatorParams p;
    RadiusLearner learner(p);
    JuggledBall ball;
    ball.rate_hz = c.rate_hz;
    ball.noise_m = c.noise_m;
    ball.dropout = c.dropout;
    ball.outlier_every = c.outlier_every;
    ball.run(learner, 20, 7);
    std::printf("[ measured ] %.0f Hz, %.1f mm: radius %.2f mm over %u bounces (%u skipped)\n",
                c.rate_hz, 1e3 * c.noise_m, 1e3 * learner.estimate().value_m,
                learner.counters().measured, learner.counters().bounces_skipped);
    EXPECT_GE(learner.counters().measured, 18u);
    EXPECT_NEAR(learner.estimate().value_m, 0.033, c.tolerance_m);
  }
}

TEST(RadiusLearner, RejectsOutOfBoundsAndForgetsOnCancelAndOffline) {
  {
    EstimatorParams p;
    p.radius_max_m = 0.03;  // the ball's 0.033 m is outside: every bounce rejected
    RadiusLearner learner(p);
    JuggledBall{}.run(learner, 5, 2);
    EXPECT_GE(learner.counters().rejected, 4u);
    EXPECT_EQ(learner.counters().measured, 0u);
    EXPECT_DOUBLE_EQ(learner.estimate().value_m, 0.02);
    EXPECT_FALSE(learner.estimate().online);
  }
  {
    EstimatorParams p;
    RadiusLearner learner(p);
    learner.on_paddle(0, Vec3::Zero(), Vec3::UnitZ(), Vec3::Zero());
    learner.on_impact(0, kG, 0.0);
    learner.cancel();  // the track was lost: that bounce is not measured
    EXPECT_EQ(learner.counters().bounces_skipped, 1u);
    EXPECT_EQ(learner.counters().measured, 0u);
  }
  {
    EstimatorParams p;
    p.radius_online = false;
    RadiusLearner learner(p);
    JuggledBall{}.run(learner, 5, 3);
    EXPECT_EQ(learner.counters().measured + learner.counters().rejected +
                  learner.counters().bounces_skipped,
              0u);
    EXPECT_DOUBLE_EQ(learner.estimate().value_m, 0.02);
  }
}

TEST(HeightFit, RecoversHeightSpeedAndDragFromEitherEnd) {
  // The shared fit of the drag and radius learners: a 0.3 s descent with k = 0.1 /m.
  BallState x = ball(1.0, 0.0);
  HeightSample s[31];
  for (int i = 0; i <= 30; ++i) {
    s[i] = HeightSample{0.01 * i, x[2], 1e6};
    for (int j = 0; j < 10; ++j) x = flight_step(x, 0.001, kG, 0.1);
  }
  // x is now 10 ms past the last sample; the true state at the last sample:
  BallState last = x;
  for (int j = 0; j < 10; ++j) last = flight_step(last, -0.001, kG, 0.1);
  HeightFit at_end{last[2] + 0.01, last[5] - 0.1, 0.0, 0.0};
  ASSERT_TRUE(fit_heights(s, 31, true, 0.3, 0.0, kG, true, 3, at_end, nullptr));
  EXPECT_NEAR(at_end.z_m, last[2], 1e-6);
  EXPECT_NEAR(at_end.vz_mps, last[5], 1e-5);
  EXPECT_NEAR(at_end.k_per_m, 0.1, 1e-4);
  HeightFit at_start{1.01, 0.1, 0.1, 0.0};  // k held at the truth
  double residual[31];
  ASSERT_TRUE(fit_heights(s, 31, false, 0.0, 0.0, kG, false, 3, at_start, residual));
  EXPECT_NEAR(at_start.z_m, 1.0, 1e-7);
  EXPECT_NEAR(at_start.vz_mps, 0.0, 1e-6);
  EXPECT_EQ(at_start.k_per_m, 0.1);
  EXPECT_EQ(at_start.k_variance, 0.0);
  EXPECT_NEAR(residual[30], 0.0, 1e-6);
}

}  // namespace
}  // namespace juggler::core
