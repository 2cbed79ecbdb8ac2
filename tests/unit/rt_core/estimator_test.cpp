#include "juggler/core/estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "juggler/core/alloc_guard.hpp"

namespace juggler::core {
namespace {

using hal::BallObservation;
using hal::Nanos;

constexpr Nanos kMs = 1'000'000;
constexpr Nanos kTick = 100'000;  // the truth is integrated at 0.1 ms
constexpr Nanos kCycle = kMs;     // control cycle
constexpr double kDrag = 0.1312;  // k of the default 40 mm, 2.7 g ball (sim::drag_per_m)

EstimatorParams params_with_drag() {
  EstimatorParams p;
  p.drag_per_m = kDrag;
  return p;
}

/// A paddle moving at constant velocity; `at(t)` is what the estimator is told at cycle t.
struct PaddleMotion {
  Vec3 p0_m{0.9, 0.1, 0.5};  // mid-plane centre at t = 0
  Vec3 v_mps = Vec3::Zero();
  double radius_m = 0.175;
  double half_thickness_m = 0.005;

  [[nodiscard]] PaddleState at(Nanos t) const {
    PaddleState s;
    s.position_m = p0_m + v_mps * hal::to_seconds(t);
    s.normal = Vec3::UnitZ();
    s.velocity_mps = v_mps;
    s.radius_m = radius_m;
    s.half_thickness_m = half_thickness_m;
    return s;
  }
};

/// The true ball: gravity and drag by RK4 at 0.1 ms, and the same impact map the estimator
/// assumes (v_n' = -e v_n relative to the paddle) when it reaches the paddle face.
struct TrueBall {
  Vec3 p, v;
  std::optional<PaddleMotion> paddle;
  double e = 0.85;
  double radius_m = 0.02;
  std::vector<Nanos> impacts;

  [[nodiscard]] Vec3 accel(const Vec3& vel) const {
    return -9.81 * Vec3::UnitZ() - kDrag * vel.norm() * vel;
  }

  void rk4(double h) {
    const Vec3 k1p = v, k1v = accel(v);
    const Vec3 k2p = v + 0.5 * h * k1v, k2v = accel(k2p);
    const Vec3 k3p = v + 0.5 * h * k2v, k3v = accel(k3p);
    const Vec3 k4p = v + h * k3v, k4v = accel(k4p);
    p += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
    v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }

  [[nodiscard]] double height(const Vec3& pos, Nanos t) const {
    return pos.z() -
           (paddle->p0_m.z() + paddle->half_thickness_m + paddle->v_mps.z() * hal::to_seconds(t));
  }

  void step(Nanos t) {  // from t to t + kTick
    const double h = hal::to_seconds(kTick);
    const Vec3 p_start = p, v_start = v;
    rk4(h);
    if (!paddle) return;
    const Vec3 rel = p - paddle->p0_m - paddle->v_mps * hal::to_seconds(t);
    const bool over = std::hypot(rel.x(), rel.y()) <= paddle->radius_m + radius_m;
    const bool crossed = height(p_start, t) >= radius_m && height(p, t + kTick) < radius_m;
    if (!(crossed && over && v.z() < paddle->v_mps.z())) return;
    // Bisect for the contact inside the tick, reflect, integrate the rest.
    double lo = 0.0, hi = h;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      p = p_start;
      v = v_start;
      rk4(mid);
      (height(p, t + hal::to_nanos(mid)) >= radius_m ? lo : hi) = mid;
    }
    p = p_start;
    v = v_start;
    rk4(lo);
    v.z() = paddle->v_mps.z() - e * (v.z() - paddle->v_mps.z());
    rk4(h - lo);
    impacts.push_back(t + hal::to_nanos(lo));
  }
};

struct Camera {
  double rate_hz = 200.0;
  double latency_s = 0.010;
  double noise_m = 0.0015;
  double dropout = 0.01;
};

struct Cycle {
  Nanos now;
  Vec3 p_true, v_true;
  BallEstimate est;
  std::vector<BallObservation> delivered;
};

struct Flight {
  Vec3 p0{0.9, 0.1, 0.8};
  Vec3 v0{0.3, -0.2, 3.0};
  double duration_s = 0.6;
  Camera camera;
  std::optional<PaddleMotion> paddle;  // the real one
  std::optional<PaddleMotion> told;    // what the estimator is told (defaults to the real one)
  std::uint64_t seed = 1;
  std::function<bool(BallObservation&)> corrupt;  // fault injection at capture; false drops it
};

struct FlightLog {
  std::vector<Cycle> cycles;
  std::vector<Nanos> impacts;  // true contact times
  std::size_t delivered = 0;
  std::uint64_t allocations = 0;  // heap allocations inside update, over the flight
};

/// Plays a flight: camera frames at `rate_hz` (dropped, noisy), delivered `latency_s` later;
/// one estimator update per 1 ms cycle with whatever arrived, compared with the truth at `now`.
FlightLog fly(const Flight& f, BallEstimator& est) {
  std::mt19937_64 rng(f.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  TrueBall ball;
  ball.p = f.p0;
  ball.v = f.v0;
  ball.paddle = f.paddle;
  const std::optional<PaddleMotion> told = f.told ? f.told : f.paddle;
  const auto frame_ticks = static_cast<Nanos>(std::llround(1e4 / f.camera.rate_hz));
  const Nanos latency = hal::to_nanos(f.camera.latency_s);
  std::deque<std::pair<Nanos, BallObservation>> in_flight;
  FlightLog run;
  std::uint32_t seq = 0;
  const auto ticks = static_cast<Nanos>(std::llround(f.duration_s * 1e4));
  for (Nanos tick = 0; tick <= ticks; ++tick) {
    const Nanos t = tick * kTick;
    if (tick % frame_ticks == 0) {
      BallObservation z{};
      z.capture_stamp_ns = t;
      z.seq = seq++;
      for (int i = 0; i < 3; ++i) z.position_m.map()[i] = ball.p[i] + f.camera.noise_m * noise(rng);
      z.sigma_m = static_cast<float>(f.camera.noise_m);
      bool keep = uniform(rng) >= f.camera.dropout;
      if (f.corrupt) keep = f.corrupt(z) && keep;
      if (keep) in_flight.emplace_back(t + latency, z);
    }
    if (t % kCycle == 0) {
      Cycle c{t, ball.p, ball.v, {}, {}};
      while (!in_flight.empty() && in_flight.front().first <= t) {
        c.delivered.push_back(in_flight.front().second);
        in_flight.pop_front();
      }
      const PaddleState paddle = told ? told->at(t) : PaddleState{};
      const std::uint64_t allocs_before = alloc::count();
      {
        const alloc::Scope scope;
        est.update(c.delivered, paddle, t, c.est);
      }
      run.allocations += alloc::count() - allocs_before;
      run.delivered += c.delivered.size();
      run.cycles.push_back(std::move(c));
    }
    ball.step(t);
  }
  run.impacts = ball.impacts;
  return run;
}

std::uint32_t counted(const EstimatorCounters& c) {
  return c.accepted + c.rejected_outlier + c.rejected_out_of_order + c.rejected_duplicate +
         c.rejected_non_finite;
}

Nanos first_tracking(const FlightLog& run) {
  for (const Cycle& c : run.cycles) {
    if (c.est.health == EstimatorHealth::kTracking) return c.now;
  }
  return -1;
}

struct Errors {
  double p_rms = 0.0, v_rms = 0.0, p_max = 0.0, v_max = 0.0;
  int n = 0;
};

Errors errors_between(const FlightLog& run, Nanos from, Nanos to) {
  Errors e;
  for (const Cycle& c : run.cycles) {
    if (c.now < from || c.now > to) continue;
    const double ep = (c.est.position_m - c.p_true).norm();
    const double ev = (c.est.velocity_mps - c.v_true).norm();
    e.p_rms += ep * ep;
    e.v_rms += ev * ev;
    e.p_max = std::max(e.p_max, ep);
    e.v_max = std::max(e.v_max, ev);
    ++e.n;
  }
  if (e.n > 0) {
    e.p_rms = std::sqrt(e.p_rms / e.n);
    e.v_rms = std::sqrt(e.v_rms / e.n);
  }
  return e;
}

void report(const std::string& key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
  std::printf("[ measured ] %s = %.6g\n", key.c_str(), value);
}

BallObservation obs(Nanos stamp, std::uint32_t seq, const Vec3& p, float sigma = 0.0015F) {
  BallObservation z{};
  z.capture_stamp_ns = stamp;
  z.seq = seq;
  z.position_m = hal::Vec3::from(p);
  z.sigma_m = sigma;
  return z;
}

/// Exact drag-free ballistic position, for hand-fed tests.
Vec3 ballistic(double t) { return Vec3(0.9 + 0.3 * t, 0.1, 0.8 + 2.0 * t - 0.5 * 9.81 * t * t); }

/// Feeds clean 200 Hz samples of `ballistic` captured at 0, 5, ... ms, delivered at capture.
void feed_ballistic(BallEstimator& est, int samples, BallEstimate& out) {
  for (int i = 0; i < samples; ++i) {
    const Nanos t = i * 5 * kMs;
    const BallObservation z = obs(t, static_cast<std::uint32_t>(i), ballistic(hal::to_seconds(t)));
    est.update({&z, 1}, PaddleState{}, t, out);
  }
}

TEST(BallEstimator, TracksNoisyFlightWithinMillimetresAtNow) {
  // 200 Hz, 10 ms latency, 1.5 mm noise, 1 % dropouts; errors at `now` from 0.1 s after the
  // track starts to the end of the 0.6 s flight, pooled over ten seeds.
  double p_sq = 0.0, v_sq = 0.0, p_max = 0.0, v_max = 0.0;
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    BallEstimator est(params_with_drag());
    Flight f;
    f.seed = seed;
    const FlightLog run = fly(f, est);
    const Nanos start = first_tracking(run);
    ASSERT_GE(start, 0);
    EXPECT_LE(start, 25 * kMs) << "three samples plus latency";
    const Errors e = errors_between(run, start + 100 * kMs, run.cycles.back().now);
    p_sq += e.p_rms * e.p_rms * e.n;
    v_sq += e.v_rms * e.v_rms * e.n;
    p_max = std::max(p_max, e.p_max);
    v_max = std::max(v_max, e.v_max);
    n += e.n;
    EXPECT_EQ(counted(est.counters()), run.delivered);
    EXPECT_EQ(est.counters().reinitialisations, 0U);
  }
  const double p_rms = std::sqrt(p_sq / n), v_rms = std::sqrt(v_sq / n);
  report("position_rms_m", p_rms);
  report("velocity_rms_mps", v_rms);
  report("position_max_m", p_max);
  report("velocity_max_mps", v_max);
  EXPECT_LT(p_rms, 2e-3);
  EXPECT_LT(v_rms, 0.1);
}

TEST(BallEstimator, CompensatesTrackerLatency) {
  BallEstimator est(params_with_drag());
  const FlightLog run = fly(Flight{}, est);
  const Nanos start = first_tracking(run) + 100 * kMs;
  double est_sq = 0.0, raw_sq = 0.0;
  int n = 0;
  std::optional<Vec3> last_raw;
  for (const Cycle& c : run.cycles) {
    if (!c.delivered.empty()) last_raw = c.delivered.back().position_m.eig();
    if (c.now < start || !last_raw) continue;
    est_sq += (c.est.position_m - c.p_true).squaredNorm();
    raw_sq += (*last_raw - c.p_true).squaredNorm();
    ++n;
  }
  const double est_rms = std::sqrt(est_sq / n), raw_rms = std::sqrt(raw_sq / n);
  report("estimate_at_now_rms_m", est_rms);
  report("last_raw_observation_rms_m", raw_rms);
  EXPECT_LT(est_rms, 0.2 * raw_rms);
}

/// Largest velocity error from the true impact to `window` after it.
double velocity_error_after_impact(const FlightLog& run, Nanos window) {
  const Nanos t_c = run.impacts.at(0);
  return errors_between(run, t_c, t_c + window).v_max;
}

Flight drop_onto(const PaddleMotion& paddle) {
  Flight f;
  f.p0 = Vec3(0.92, 0.08, 1.0);
  f.v0 = Vec3(0.1, 0.0, 0.0);
  f.duration_s = 0.45;
  f.paddle = paddle;
  return f;
}

void check_impact(const PaddleMotion& paddle, const std::string& name) {
  // Default tuning: until the first post-impact sample arrives (latency 10 ms) the estimate is
  // the prediction alone, so its error shows whether the jump was predicted.
  BallEstimator est(params_with_drag());
  const FlightLog run = fly(drop_onto(paddle), est);
  ASSERT_EQ(run.impacts.size(), 1U);
  const double predicted_err = velocity_error_after_impact(run, 10 * kMs);
  const double default_err = velocity_error_after_impact(run, 20 * kMs);
  EXPECT_EQ(est.counters().impacts, 1U);
  EXPECT_EQ(est.counters().reinitialisations, 0U);
  int flagged = 0;
  for (const Cycle& c : run.cycles) {
    if (!c.est.impact_since_last_cycle) continue;
    ++flagged;
    EXPECT_GE(c.now, run.impacts[0]) << "flagged in the first cycle after the true impact";
    EXPECT_LT(c.now, run.impacts[0] + kCycle);
  }
  EXPECT_EQ(flagged, 1);

  // The truth uses the estimator's impact map exactly, so the uncertainty added at the impact
  // can be small; the default 0.3 m/s is sized for a real paddle, and with it the filter
  // rightly lets the first noisy post-impact samples move the velocity by about that much.
  EstimatorParams exact = params_with_drag();
  exact.impact_velocity_sigma = 0.1;
  BallEstimator tuned(exact);
  const double err = velocity_error_after_impact(fly(drop_onto(paddle), tuned), 20 * kMs);

  // The same flight, the estimator told the paddle is far away: it cannot predict the jump.
  BallEstimator blind(params_with_drag());
  Flight f = drop_onto(paddle);
  PaddleMotion far = paddle;
  far.p0_m.z() = -10.0;
  f.told = far;
  const double blind_err = velocity_error_after_impact(fly(f, blind), 20 * kMs);
  EXPECT_EQ(blind.counters().impacts, 0U);

  report(name + "_predicted_velocity_error_max_mps", predicted_err);
  report(name + "_default_sigma_velocity_error_max_mps", default_err);
  report(name + "_velocity_error_max_mps", err);
  report(name + "_unpredicted_velocity_error_max_mps", blind_err);
  EXPECT_LT(predicted_err, 0.05);
  EXPECT_LT(err, 0.3);
  EXPECT_GT(blind_err, 3.0);
}

TEST(BallEstimator, PredictsVelocityJumpAtStaticPaddle) {
  check_impact(PaddleMotion{}, "static_paddle");
}

TEST(BallEstimator, PredictsVelocityJumpAtPaddleMovingUp) {
  PaddleMotion up;
  up.p0_m.z() = 0.3;
  up.v_mps = Vec3(0.0, 0.0, 1.0);
  check_impact(up, "rising_paddle");
}

TEST(BallEstimator, GatesOutlierAndBarelyMoves) {
  const Nanos jump_at = 300 * kMs;
  // The twin flight drops that sample instead: a rejected sample must act like a lost one.
  Flight clean;
  clean.corrupt = [&](BallObservation& z) { return z.capture_stamp_ns != jump_at; };
  Flight jumped;
  jumped.corrupt = [&](BallObservation& z) {
    if (z.capture_stamp_ns == jump_at) z.position_m.map().z() += 0.3;
    return true;
  };
  BallEstimator a(params_with_drag()), b(params_with_drag());
  const FlightLog ra = fly(clean, a);
  const FlightLog rb = fly(jumped, b);
  EXPECT_EQ(b.counters().rejected_outlier, a.counters().rejected_outlier + 1);
  EXPECT_EQ(b.counters().reinitialisations, 0U);
  double moved = 0.0;
  for (std::size_t i = 0; i < ra.cycles.size(); ++i) {
    moved = std::max(moved, (ra.cycles[i].est.position_m - rb.cycles[i].est.position_m).norm());
  }
  EXPECT_LT(moved, 1e-9) << "a gated sample must not touch the state";
}

TEST(BallEstimator, ReinitialisesAfterPersistentJump) {
  // From 0.3 s the tracker follows something 0.3 m away (another ball, a recalibration).
  const Nanos jump_at = 300 * kMs;
  const Vec3 offset(0.3, 0.0, 0.0);
  Flight f;
  f.corrupt = [&](BallObservation& z) {
    if (z.capture_stamp_ns >= jump_at) z.position_m.map() += offset;
    return true;
  };
  const EstimatorParams params = params_with_drag();
  BallEstimator est(params);
  const FlightLog run = fly(f, est);
  EXPECT_EQ(est.counters().reinitialisations, 1U);
  EXPECT_GE(est.counters().rejected_outlier,
            static_cast<std::uint32_t>(params.reinit_after_rejections));
  EXPECT_EQ(counted(est.counters()), run.delivered);
  // Tracking the new position 0.1 s after the jump.
  for (const Cycle& c : run.cycles) {
    if (c.now < jump_at + 100 * kMs) continue;
    EXPECT_LT((c.est.position_m - (c.p_true + offset)).norm(), 5e-3) << "at " << c.now;
    EXPECT_EQ(c.est.health, EstimatorHealth::kTracking);
  }
}

TEST(BallEstimator, RejectsOutOfOrderSamples) {
  BallEstimator est(params_with_drag());
  BallEstimate out;
  feed_ballistic(est, 10, out);  // last at 45 ms
  const BallObservation old = obs(42 * kMs, 100, ballistic(0.042));
  const BallObservation future = obs(60 * kMs, 101, ballistic(0.060));
  est.update({&old, 1}, PaddleState{}, 50 * kMs, out);
  est.update({&future, 1}, PaddleState{}, 51 * kMs, out);  // captured after `now`
  EXPECT_EQ(est.counters().rejected_out_of_order, 2U);
  EXPECT_EQ(est.counters().accepted, 10U);
  EXPECT_EQ(out.last_observation_stamp, 45 * kMs);
}

TEST(BallEstimator, FusesReorderedBatchInStampOrder) {
  BallEstimator est(params_with_drag());
  BallEstimate out;
  feed_ballistic(est, 10, out);
  const BallObservation batch[] = {obs(55 * kMs, 11, ballistic(0.055)),
                                   obs(50 * kMs, 10, ballistic(0.050))};
  est.update(batch, PaddleState{}, 55 * kMs, out);
  EXPECT_EQ(est.counters().accepted, 12U);
  EXPECT_EQ(est.counters().rejected_out_of_order, 0U);
  EXPECT_EQ(out.last_observation_stamp, 55 * kMs);
}

TEST(BallEstimator, RejectsDuplicateSamples) {
  BallEstimator est(params_with_drag());
  BallEstimate out;
  feed_ballistic(est, 10, out);  // last: stamp 45 ms, seq 9
  const BallObservation same = obs(45 * kMs, 9, ballistic(0.045));
  const BallObservation same_seq = obs(47 * kMs, 9, ballistic(0.047));
  const BallObservation same_stamp = obs(45 * kMs, 10, ballistic(0.045));
  const BallObservation twice[] = {obs(50 * kMs, 10, ballistic(0.050)),
                                   obs(50 * kMs, 10, ballistic(0.050))};
  est.update({&same, 1}, PaddleState{}, 48 * kMs, out);
  est.update({&same_seq, 1}, PaddleState{}, 49 * kMs, out);
  est.update({&same_stamp, 1}, PaddleState{}, 49 * kMs, out);
  est.update(twice, PaddleState{}, 50 * kMs, out);
  EXPECT_EQ(est.counters().rejected_duplicate, 4U);
  EXPECT_EQ(est.counters().accepted, 11U);
}

TEST(BallEstimator, RejectsNonFiniteSamples) {
  BallEstimator est(params_with_drag());
  BallEstimate out;
  feed_ballistic(est, 10, out);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  BallObservation bad[] = {obs(50 * kMs, 10, Vec3(nan, 0.1, 0.8)),
                           obs(51 * kMs, 11, ballistic(0.051)), obs(52 * kMs, 12, ballistic(0.052)),
                           obs(53 * kMs, 13, ballistic(0.053))};
  bad[1].sigma_m = std::numeric_limits<float>::infinity();
  bad[2].sigma_m = std::numeric_limits<float>::quiet_NaN();
  bad[3].position_m.map().y() = std::numeric_limits<double>::infinity();
  est.update(bad, PaddleState{}, 55 * kMs, out);
  EXPECT_EQ(est.counters().rejected_non_finite, 4U);
  EXPECT_EQ(out.last_observation_stamp, 45 * kMs);
  EXPECT_TRUE(out.position_m.allFinite() && out.velocity_mps.allFinite());
  EXPECT_LT((out.position_m - ballistic(0.055)).norm(), 2e-3);
}

TEST(BallEstimator, HealthGoesNoTrackTrackingCoastingLost) {
  const EstimatorParams params;  // no drag: the prediction while lost must follow `ballistic`
  BallEstimator est(params);
  BallEstimate out;
  est.update({}, PaddleState{}, 0, out);
  EXPECT_EQ(out.health, EstimatorHealth::kNoTrack);
  EXPECT_TRUE(std::isinf(out.velocity_sigma_mps));

  // 200 Hz samples, 10 ms latency, 1 ms cycles, until 0.2 s; then nothing.
  std::vector<EstimatorHealth> seen;
  Nanos coasting_at = -1, lost_at = -1;
  const Nanos last_delivery = 200 * kMs;
  for (Nanos now = 0; now <= 800 * kMs; now += kCycle) {
    std::vector<BallObservation> z;
    if (now >= 10 * kMs && now <= last_delivery && now % (5 * kMs) == 0) {
      const Nanos t = now - 10 * kMs;
      z.push_back(obs(t, static_cast<std::uint32_t>(t / (5 * kMs)), ballistic(hal::to_seconds(t))));
    }
    est.update(z, PaddleState{}, now, out);
    if (seen.empty() || seen.back() != out.health) seen.push_back(out.health);
    if (out.health == EstimatorHealth::kCoasting && coasting_at < 0) coasting_at = now;
    if (out.health == EstimatorHealth::kLost && lost_at < 0) lost_at = now;
    EXPECT_EQ(out.stamp, now);
    EXPECT_TRUE(out.position_m.allFinite() && out.velocity_mps.allFinite());
  }
  const std::vector<EstimatorHealth> expected{EstimatorHealth::kNoTrack, EstimatorHealth::kTracking,
                                              EstimatorHealth::kCoasting, EstimatorHealth::kLost};
  EXPECT_EQ(seen, expected);
  EXPECT_GT(coasting_at, last_delivery + 10 * kMs);
  EXPECT_LE(coasting_at, last_delivery + 20 * kMs);
  EXPECT_EQ(lost_at, last_delivery + hal::to_nanos(params.lost_after_s) + kCycle);
  // Still predicting while lost: with no drag this would be the ballistic curve exactly.
  EXPECT_LT((out.position_m - ballistic(0.8)).norm(), 0.05);
  EXPECT_GT(out.position_sigma_m, 0.01);

  // A new track after loss (from three samples), counted as a re-initialisation.
  const BallObservation z1 = obs(900 * kMs, 500, Vec3(1, 0, 1)),
                        z2 = obs(905 * kMs, 501, Vec3(1, 0, 1)),
                        z3 = obs(910 * kMs, 502, Vec3(1, 0, 1));
  est.update({&z1, 1}, PaddleState{}, 910 * kMs, out);
  EXPECT_EQ(out.health, EstimatorHealth::kNoTrack);
  est.update({&z2, 1}, PaddleState{}, 915 * kMs, out);
  EXPECT_EQ(out.health, EstimatorHealth::kNoTrack);
  est.update({&z3, 1}, PaddleState{}, 920 * kMs, out);
  EXPECT_EQ(out.health, EstimatorHealth::kTracking);
  EXPECT_EQ(est.counters().reinitialisations, 1U);

  est.reset();
  est.update({}, PaddleState{}, 916 * kMs, out);
  EXPECT_EQ(out.health, EstimatorHealth::kNoTrack);
  EXPECT_EQ(est.counters().accepted, 0U);
}

TEST(BallEstimator, TracksPerfect20HzSensorWithSigmaZero) {
  // The paper's sensor: exact positions at 20 Hz, no latency, no dropouts, sigma 0.
  Flight f;
  f.camera = Camera{20.0, 0.0, 0.0, 0.0};
  f.duration_s = 0.6;
  BallEstimator est(params_with_drag());
  const FlightLog run = fly(f, est);
  const Nanos start = first_tracking(run);
  ASSERT_GE(start, 0);
  const Errors e = errors_between(run, start + 100 * kMs, run.cycles.back().now);
  report("perfect20hz_position_rms_m", e.p_rms);
  report("perfect20hz_velocity_rms_mps", e.v_rms);
  EXPECT_LT(e.p_rms, 1e-3);
  EXPECT_LT(e.v_rms, 0.02);
  EXPECT_EQ(est.counters().accepted, run.delivered);
  for (const Cycle& c : run.cycles) {
    if (c.now < start) continue;
    EXPECT_EQ(c.est.health, EstimatorHealth::kTracking) << "at " << c.now;
    EXPECT_TRUE(std::isfinite(c.est.position_sigma_m) && std::isfinite(c.est.velocity_sigma_mps));
  }
}

TEST(BallEstimator, UpdateAllocatesNothingOnAnyPath) {
  ASSERT_TRUE(alloc::hooked());
  ASSERT_TRUE(alloc::self_test());
  // A bounce, a single outlier, non-finite samples, duplicates, a late sample, a persistent
  // jump (re-initialisation), then silence until lost.
  Flight f = drop_onto(PaddleMotion{});
  f.duration_s = 1.0;
  f.corrupt = [](BallObservation& z) {
    const Nanos t = z.capture_stamp_ns;
    if (t == 100 * kMs) z.position_m.map().x() += 0.3;
    if (t == 150 * kMs) z.sigma_m = std::numeric_limits<float>::quiet_NaN();
    if (t == 200 * kMs) z.seq -= 1;                     // duplicate seq
    if (t == 250 * kMs) z.capture_stamp_ns -= 8 * kMs;  // older than the last fused
    if (t >= 400 * kMs) z.position_m.map().y() += 0.3;
    return t < 600 * kMs;
  };
  BallEstimator est(params_with_drag());
  const FlightLog run = fly(f, est);
  const EstimatorCounters& c = est.counters();
  EXPECT_EQ(c.impacts, 1U);
  EXPECT_GE(c.rejected_outlier, 5U);
  EXPECT_EQ(c.rejected_non_finite, 1U);
  EXPECT_EQ(c.rejected_duplicate, 1U);
  EXPECT_EQ(c.rejected_out_of_order, 1U);
  EXPECT_EQ(c.reinitialisations, 1U);
  EXPECT_EQ(run.cycles.back().est.health, EstimatorHealth::kLost);
  EXPECT_EQ(run.allocations, 0U);
}

}  // namespace
}  // namespace juggler::core
