// The ball estimator against a truth it does not share code with: a ball integrated here with
// drag computed from Cd, air density and radius, bouncing on a tilted, moving, accelerating and
// rotating paddle with its own impact model (restitution along the paddle normal, relative to
// the velocity of the paddle's contact point). Also: tracker restarts and clock steps, and
// tracks that must not start from samples straddling an impact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/estimator.hpp"

namespace juggler::core {
namespace {

using hal::BallObservation;
using hal::Nanos;
using Vec2 = Eigen::Vector2d;

constexpr Nanos kMs = 1'000'000;
constexpr Nanos kTick = 50'000;  // the truth is integrated at 0.05 ms
constexpr Nanos kCycle = kMs;    // control cycle
constexpr double kPi = 3.14159265358979323846;

// The ball and the air of cfg/sim.yaml.
constexpr double kBallRadius_m = 0.02;
constexpr double kBallMass_kg = 0.0027;
constexpr double kCd = 0.47;
constexpr double kAirDensity_kgpm3 = 1.2;
constexpr double kRestitution = 0.85;
constexpr double kPaddleRadius_m = 0.175;
constexpr double kPaddleHalfThickness_m = 0.005;
// k = 0.5 rho Cd A / m of the ball above (1/m): 0.1312.
constexpr double kSimDrag_per_m =
    0.5 * kAirDensity_kgpm3 * kCd * kPi * kBallRadius_m * kBallRadius_m / kBallMass_kg;

/// The estimator as the sim config sets it up (cfg/sim.yaml estimator section).
EstimatorParams sim_params() {
  EstimatorParams p;
  p.drag_per_m = 0.1312;
  p.restitution = 0.85;
  p.ball_radius_m = 0.02;
  return p;
}

/// The paddle: its centre translates along sinusoids (so it accelerates); its face tilts the
/// way a juggling controller would (toward the ball's offset and against its lateral velocity,
/// around a constant bias, through a rate-limited first-order lag), so it rotates during impacts.
struct Paddle {
  Vec3 centre0_m{0.88, 0.0, 0.45};
  Vec2 amplitude_m{0.02, 0.015};  // x, y sinusoids
  Vec2 frequency_hz{0.7, 0.9};
  Vec2 phase_rad{0.0, 1.0};
  // Height: a hit upward at `hit_speed_mps` while the ball comes down close above, else back
  // toward the home height; acceleration limited.
  double hit_speed_mps = 0.3, accel_max_mps2 = 8.0, z_gain_per_s = 3.0;
  double z = 0.45, vz = 0.0, tick_start_s = 0.0;
  double roll_bias_rad = 0.04, pitch_bias_rad = -0.03;
  double tilt_time_constant_s = 0.05, tilt_rate_max_rad_s = 2.0, tilt_max_rad = 0.2;
  // Tilt state, rates held over one integration tick.
  double roll = 0.04, pitch = -0.03, roll_rate = 0.0, pitch_rate = 0.0;

  [[nodiscard]] Vec3 centre(double t) const {
    Vec3 c = centre0_m;
    for (int i = 0; i < 2; ++i) {
      c[i] += amplitude_m[i] * std::sin(2 * kPi * frequency_hz[i] * t + phase_rad[i]);
    }
    c.z() = z + vz * (t - tick_start_s);
    return c;
  }
  [[nodiscard]] Vec3 centre_velocity(double t) const {
    Vec3 v;
    for (int i = 0; i < 2; ++i) {
      const double w = 2 * kPi * frequency_hz[i];
      v[i] = amplitude_m[i] * w * std::cos(w * t + phase_rad[i]);
    }
    v.z() = vz;
    return v;
  }
  /// Face normal `tau` seconds into the current tick: e_z rotated by roll about x, then pitch
  /// about y.
  [[nodiscard]] Vec3 normal(double tau) const {
    const double r = roll + roll_rate * tau, p = pitch + pitch_rate * tau;
    return Vec3(std::sin(p) * std::cos(r), -std::sin(r), std::cos(p) * std::cos(r));
  }
  [[nodiscard]] Vec3 angular_velocity(double tau) const {
    // omega = pitch_rate e_y + Ry(pitch) roll_rate e_x
    const double p = pitch + pitch_rate * tau;
    return Vec3(std::cos(p) * roll_rate, pitch_rate, -std::sin(p) * roll_rate);
  }
  /// Sets the tilt rates for the next tick from the ball's state (world frame).
  void steer(const Vec3& ball_p, const Vec3& ball_v, double t) {
    const Vec3 d = ball_p - centre(t);
    const double k = 1.0 / ((1.0 + kRestitution) * 3.0);  // lateral kick per radian of tilt
    const double nx = std::clamp(-k * (ball_v.x() + 2.0 * d.x()), -tilt_max_rad, tilt_max_rad);
    const double ny = std::clamp(-k * (ball_v.y() + 2.0 * d.y()), -tilt_max_rad, tilt_max_rad);
    const double pitch_target = pitch_bias_rad + nx, roll_target = roll_bias_rad - ny;
    const double w_max = tilt_rate_max_rad_s;
    pitch_rate = std::clamp((pitch_target - pitch) / tilt_time_constant_s, -w_max, w_max);
    roll_rate = std::clamp((roll_target - roll) / tilt_time_constant_s, -w_max, w_max);
    const bool hit = ball_v.z() < 0.0 && d.z() < 0.15;
    const double vz_target = hit ? hit_speed_mps : -z_gain_per_s * (z - centre0_m.z());
    vz_accel = std::clamp((vz_target - vz) / 0.03, -accel_max_mps2, accel_max_mps2);
    tick_start_s = t;
  }
  double vz_accel = 0.0;
  void advance(double h) {
    z += vz * h;
    vz += vz_accel * h;
    tick_start_s += h;
    roll += roll_rate * h;
    pitch += pitch_rate * h;
  }
};

/// The true world: ball under gravity and quadratic drag (0.5 rho Cd A |v| v / m, RK4 at
/// 0.05 ms), optionally bouncing on the paddle.
struct World {
  Vec3 p, v;
  double drag_per_m = kSimDrag_per_m;  ///< k of the true ball (1/m)
  bool has_paddle = false;
  Paddle paddle;
  std::vector<Nanos> impacts;
  /// The restitution of impact i (0-based); kRestitution if empty.
  std::function<double(std::size_t)> restitution;

  [[nodiscard]] Vec3 accel(const Vec3& vel) const {
    return Vec3(0, 0, -9.81) - drag_per_m * vel.norm() * vel;
  }
  void rk4(Vec3& pos, Vec3& vel, double h) const {
    const Vec3 k1p = vel, k1v = accel(vel);
    const Vec3 k2p = vel + 0.5 * h * k1v, k2v = accel(k2p);
    const Vec3 k3p = vel + 0.5 * h * k2v, k3v = accel(k3p);
    const Vec3 k4p = vel + h * k3v, k4v = accel(k4p);
    pos += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
    vel += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  /// The contact gap: ball centre's height above the striking face minus the ball radius, at
  /// `tau` into the tick that starts at `t`.
  [[nodiscard]] double gap(const Vec3& pos, double t, double tau) const {
    return (pos - paddle.centre(t + tau)).dot(paddle.normal(tau)) - kPaddleHalfThickness_m -
           kBallRadius_m;
  }
  [[nodiscard]] bool over_paddle(const Vec3& pos, double t, double tau) const {
    const Vec3 rel = pos - paddle.centre(t + tau);
    const Vec3 n = paddle.normal(tau);
    return (rel - rel.dot(n) * n).norm() <= kPaddleRadius_m + kBallRadius_m;
  }

  void step(Nanos now) {  // from now to now + kTick
    const double t = hal::to_seconds(now);
    const double h = hal::to_seconds(kTick);
    const Vec3 p0 = p, v0 = v;
    if (has_paddle) paddle.steer(p, v, t);
    rk4(p, v, h);
    if (has_paddle && gap(p0, t, 0.0) >= 0.0 && gap(p, t, h) < 0.0 && over_paddle(p, t, h)) {
      double lo = 0.0, hi = h;  // bisect for the touch
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        Vec3 pm = p0, vm = v0;
        rk4(pm, vm, mid);
        (gap(pm, t, mid) >= 0.0 ? lo : hi) = mid;
      }
      p = p0;
      v = v0;
      rk4(p, v, lo);
      const Vec3 n = paddle.normal(lo);
      const Vec3 c = paddle.centre(t + lo);
      const Vec3 contact = p - kBallRadius_m * n;
      const Vec3 v_point =
          paddle.centre_velocity(t + lo) + paddle.angular_velocity(lo).cross(contact - c);
      const Vec3 rel = v - v_point;
      if (rel.dot(n) < 0.0) {
        const double e = restitution ? restitution(impacts.size()) : kRestitution;
        v = v_point + rel - (1.0 + e) * rel.dot(n) * n;
        impacts.push_back(now + hal::to_nanos(lo));
      }
      rk4(p, v, h - lo);
    }
    if (has_paddle) paddle.advance(h);
  }

  /// What the estimator is told at cycle time `now` (the executive gets it from kinematics).
  [[nodiscard]] PaddleState told(Nanos now) const {
    PaddleState s;
    if (!has_paddle) return s;
    const double t = hal::to_seconds(now);
    s.position_m = paddle.centre(t);
    s.normal = paddle.normal(0.0);
    s.velocity_mps = paddle.centre_velocity(t);
    s.radius_m = kPaddleRadius_m;
    s.half_thickness_m = kPaddleHalfThickness_m;
    return s;
  }
};

/// The default camera of cfg/sim.yaml.
struct Camera {
  double rate_hz = 200.0;
  double latency_s = 0.010;
  double noise_m = 0.0015;
  double dropout = 0.01;
};

struct Flight {
  Vec3 p0{0.9, 0.1, 0.8};
  Vec3 v0{0.3, -0.2, 3.0};
  double duration_s = 1.0;
  bool paddle = false;
  Camera camera;
  std::uint64_t seed = 1;
  /// Fault injection at capture (the stamp and seq the tracker reports); false drops it.
  std::function<bool(BallObservation&)> corrupt;
  std::function<double(std::size_t)> restitution;  ///< of impact i; kRestitution if empty
  double hit_speed_mps = 0.3;                      ///< the paddle's upward speed at a hit
  double drag_per_m = kSimDrag_per_m;              ///< the true ball's k (1/m)
};

struct Cycle {
  Nanos now;
  Vec3 p_true, v_true;
  BallEstimate est;
  double drag_per_m = 0.0;       ///< the drag estimate in use after the cycle
  double drag_last_per_m = 0.0;  ///< the latest flight's measurement
  std::uint32_t drag_measured = 0;
};

struct Log {
  std::vector<Cycle> cycles;
  std::vector<Nanos> impacts;
  std::uint64_t allocations = 0;
};

Log fly(const Flight& f, BallEstimator& est) {
  std::mt19937_64 rng(f.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  World w;
  w.p = f.p0;
  w.v = f.v0;
  w.has_paddle = f.paddle;
  w.drag_per_m = f.drag_per_m;
  w.restitution = f.restitution;
  w.paddle.hit_speed_mps = f.hit_speed_mps;
  const Nanos frame = hal::to_nanos(1.0 / f.camera.rate_hz);
  const Nanos latency = hal::to_nanos(f.camera.latency_s);
  std::deque<std::pair<Nanos, BallObservation>> in_flight;
  std::vector<BallObservation> delivered;
  delivered.reserve(16);
  Log log;
  std::uint32_t seq = 0;
  const Nanos end = hal::to_nanos(f.duration_s);
  for (Nanos t = 0; t <= end; t += kTick) {
    if (t % frame == 0) {
      BallObservation z{};
      z.capture_stamp_ns = t;
      z.seq = seq++;
      for (int i = 0; i < 3; ++i) z.position_m.map()[i] = w.p[i] + f.camera.noise_m * noise(rng);
      z.sigma_m = static_cast<float>(f.camera.noise_m);
      bool keep = uniform(rng) >= f.camera.dropout;
      if (f.corrupt) keep = f.corrupt(z) && keep;
      if (keep) in_flight.emplace_back(t + latency, z);
    }
    if (t % kCycle == 0) {
      delivered.clear();
      while (!in_flight.empty() && in_flight.front().first <= t) {
        delivered.push_back(in_flight.front().second);
        in_flight.pop_front();
      }
      Cycle c{t, w.p, w.v, {}};
      const PaddleState paddle = w.told(t);
      const std::uint64_t before = alloc::count();
      {
        const alloc::Scope scope;
        est.update(delivered, paddle, t, c.est);
      }
      log.allocations += alloc::count() - before;
      c.drag_per_m = est.drag_per_m();
      c.drag_last_per_m = est.drag_estimate().last_per_m;
      c.drag_measured = est.drag_learner().counters().measured;
      log.cycles.push_back(c);
    }
    w.step(t);
  }
  log.impacts = w.impacts;
  return log;
}

struct Errors {
  double p_sq = 0.0, v_sq = 0.0, p_max = 0.0, v_max = 0.0;
  int n = 0;
  void add(const Cycle& c) {
    const double ep = (c.est.position_m - c.p_true).norm();
    const double ev = (c.est.velocity_mps - c.v_true).norm();
    p_sq += ep * ep;
    v_sq += ev * ev;
    p_max = std::max(p_max, ep);
    v_max = std::max(v_max, ev);
    ++n;
  }
  [[nodiscard]] double p_rms() const { return std::sqrt(p_sq / n); }
  [[nodiscard]] double v_rms() const { return std::sqrt(v_sq / n); }
};

Nanos first_tracking(const Log& log, Nanos from = 0) {
  for (const Cycle& c : log.cycles) {
    if (c.now >= from && c.est.health == EstimatorHealth::kTracking) return c.now;
  }
  return -1;
}

void report(const std::string& key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
  std::printf("[ measured ] %s = %.6g\n", key.c_str(), value);
}

/// Errors at the cycle time, from 0.1 s after the track starts to the end, pooled over seeds.
/// A cycle less than one cycle from a true impact is left out of the figures: whether the
/// estimate there is already past the impact depends on where in the cycle the impact falls.
/// `impact_cycles` counts those and `impact_cycles_wrong` those of them more than 1 m/s off.
struct Accuracy {
  Errors e;
  int impact_cycles = 0, impact_cycles_wrong = 0, impacts = 0;
};

Accuracy accuracy(const std::vector<Flight>& flights, const EstimatorParams& params, int seeds) {
  Accuracy a;
  for (const Flight& base : flights) {
    for (int s = 1; s <= seeds; ++s) {
      Flight f = base;
      f.seed = static_cast<std::uint64_t>(s);
      BallEstimator est(params);
      const Log log = fly(f, est);
      const Nanos start = first_tracking(log);
      EXPECT_GE(start, 0);
      EXPECT_LE(start, 25 * kMs) << "three samples plus latency";
      EXPECT_EQ(est.counters().track_restarts, 0U);
      EXPECT_EQ(est.counters().reinitialisations, 0U);
      EXPECT_EQ(est.counters().impacts, log.impacts.size());
      EXPECT_EQ(log.allocations, 0U);
      a.impacts += static_cast<int>(log.impacts.size());
      for (const Cycle& c : log.cycles) {
        if (c.now < start + 100 * kMs) continue;
        EXPECT_EQ(c.est.health, EstimatorHealth::kTracking) << "at " << c.now;
        const bool at_impact = std::any_of(log.impacts.begin(), log.impacts.end(), [&](Nanos t) {
          return c.now > t - kCycle && c.now < t + kCycle;
        });
        if (at_impact) {
          ++a.impact_cycles;
          if ((c.est.velocity_mps - c.v_true).norm() > 1.0) ++a.impact_cycles_wrong;
        } else {
          a.e.add(c);
        }
      }
    }
  }
  return a;
}

/// Throws of 3 to 6 m/s, up to 1.6 m of climb: drag matters (up to half of g).
std::vector<Flight> free_flights() {
  std::vector<Flight> f(3);
  f[0].v0 = Vec3(0.3, -0.2, 3.0);
  f[0].duration_s = 0.7;
  f[1].v0 = Vec3(1.0, 0.5, 5.0);
  f[1].duration_s = 1.0;
  f[2].p0 = Vec3(0.6, -0.3, 0.5);
  f[2].v0 = Vec3(2.5, 1.0, 5.5);
  f[2].duration_s = 1.1;
  return f;
}

/// Bounces on the tilted, moving, accelerating paddle.
std::vector<Flight> paddle_flights() {
  Flight f;
  f.paddle = true;
  f.p0 = Vec3(0.90, 0.02, 0.9);
  f.v0 = Vec3(-0.02, 0.0, 0.0);
  f.duration_s = 2.0;
  return {f};
}

void report(const std::string& prefix, const Accuracy& a) {
  report(prefix + "_position_rms_m", a.e.p_rms());
  report(prefix + "_velocity_rms_mps", a.e.v_rms());
  report(prefix + "_position_max_m", a.e.p_max);
  report(prefix + "_velocity_max_mps", a.e.v_max);
  report(prefix + "_impacts", a.impacts);
  report(prefix + "_impact_cycles", a.impact_cycles);
  report(prefix + "_impact_cycles_wrong", a.impact_cycles_wrong);
}

// The bounds of BouncingOnTiltedMovingPaddleErrorsAtCycleTime on the largest errors.
constexpr double kPaddlePositionMaxBound_m = 1.5 * 0.00875;
constexpr double kPaddleVelocityMaxBound_mps = 1.5 * 0.407;

// Measured with 10 seeds on this estimator (the report lines); the bounds are 1.5 x those.
TEST(BallEstimatorTruth, FreeFlightErrorsAtCycleTime) {
  const Accuracy a = accuracy(free_flights(), sim_params(), 10);
  report("free", a);
  EXPECT_LT(a.e.p_rms(), 1.5 * 0.000922);
  EXPECT_LT(a.e.v_rms(), 1.5 * 0.00901);
  EXPECT_LT(a.e.p_max, 1.5 * 0.00287);
  EXPECT_LT(a.e.v_max, 1.5 * 0.0340);
}

TEST(BallEstimatorTruth, BouncingOnTiltedMovingPaddleErrorsAtCycleTime) {
  const Accuracy a = accuracy(paddle_flights(), sim_params(), 10);
  report("paddle", a);
  EXPECT_EQ(a.impacts, 40) << "four bounces in each flight";
  // 7 of 40 measured: the rest of the time the jump lands in the right cycle.
  EXPECT_LE(a.impact_cycles_wrong, 10) << "a predicted impact is at most a cycle off";
  EXPECT_LT(a.e.p_rms(), 1.5 * 0.00127);
  EXPECT_LT(a.e.v_rms(), 1.5 * 0.0409);
  EXPECT_LT(a.e.p_max, kPaddlePositionMaxBound_m);
  EXPECT_LT(a.e.v_max, kPaddleVelocityMaxBound_mps);
}

bool near_impact(const Log& log, Nanos now) {
  return std::any_of(log.impacts.begin(), log.impacts.end(),
                     [&](Nanos t) { return now > t - kCycle && now < t + kCycle; });
}

/// The tracker restarts at capture time `at`: from then on it reports stamps shifted by
/// `shift` (and seq from 0 if `seq_restarts`).
struct Restart {
  const char* name;
  Nanos shift;
  bool seq_restarts;
};

/// Recovery time: from the restart to the first cycle from which, to the end of the flight,
/// health is kTracking and the errors are inside the bounds of uninterrupted tracking on the
/// same flights (cycles next to an impact aside). -1 if never.
Nanos recovery(const Log& log, Nanos at) {
  Nanos recovered = -1;
  for (const Cycle& c : log.cycles) {
    if (c.now < at || near_impact(log, c.now)) continue;
    const bool good = c.est.health == EstimatorHealth::kTracking &&
                      (c.est.position_m - c.p_true).norm() < kPaddlePositionMaxBound_m &&
                      (c.est.velocity_mps - c.v_true).norm() < kPaddleVelocityMaxBound_mps;
    if (!good) {
      recovered = -1;
    } else if (recovered < 0) {
      recovered = c.now;
    }
  }
  return recovered < 0 ? -1 : recovered - at;
}

// Acceptance 4: a tracker restart mid-flight (seq and stamps start over) is recovered within
// 0.5 s; so are clock steps either way and a seq restart on a continuous clock.
TEST(BallEstimatorTruth, RecoversFromTrackerRestartMidFlight) {
  const Nanos at = 700 * kMs;  // the ball on its way down to the second bounce (0.85 s)
  const Restart cases[] = {
      {"restart_stamps_back_5s_seq_0", -5'000 * kMs, true},
      {"restart_stamps_forward_5s_seq_0", 5'000 * kMs, true},
      {"clock_step_back_5s", -5'000 * kMs, false},
      {"clock_step_back_40ms", -40 * kMs, false},
      {"clock_step_forward_2s", 2'000 * kMs, false},
      {"seq_restart_same_clock", 0, true},
  };
  for (const Restart& r : cases) {
    Nanos worst = 0;
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      Flight f = paddle_flights()[0];
      f.duration_s = 1.6;
      f.seed = seed;
      std::uint32_t seq_at = 0;
      bool first = true;
      f.corrupt = [&](BallObservation& z) {
        if (z.capture_stamp_ns < at) return true;
        if (first) seq_at = z.seq;
        first = false;
        z.capture_stamp_ns += r.shift;
        if (r.seq_restarts) z.seq -= seq_at;
        return true;
      };
      BallEstimator est(sim_params());
      const Log log = fly(f, est);
      const Nanos t = recovery(log, at);
      EXPECT_GE(t, 0) << r.name << " seed " << seed;
      EXPECT_LE(t, 500 * kMs) << r.name << " seed " << seed;
      worst = std::max(worst, t);
      EXPECT_EQ(est.counters().track_restarts, 1U) << r.name;
      EXPECT_EQ(est.counters().reinitialisations, 1U) << r.name;
      EXPECT_EQ(est.counters().impacts, log.impacts.size()) << r.name;
      EXPECT_EQ(log.allocations, 0U);
      bool reacquiring_seen = false;
      for (const Cycle& c : log.cycles) {
        if (c.now < at) {
          EXPECT_NE(c.est.health, EstimatorHealth::kReacquiring);
        } else if (c.now < at + 100 * kMs) {
          reacquiring_seen |= c.est.health == EstimatorHealth::kReacquiring;
        }
      }
      EXPECT_TRUE(reacquiring_seen) << r.name;
    }
    report(std::string(r.name) + "_worst_recovery_s", hal::to_seconds(worst));
  }
}

TEST(BallEstimatorTruth, LoneOutOfOrderSamplesDoNotRestartTheTrack) {
  // Every 50th frame is reported 12 ms early (older than the last accepted one), every 70th
  // with seq 0: each is rejected, nothing restarts.
  Flight f = paddle_flights()[0];
  f.corrupt = [](BallObservation& z) {
    if (z.seq % 50 == 49) z.capture_stamp_ns -= 12 * kMs;
    if (z.seq % 70 == 69) z.seq = 0;
    return true;
  };
  BallEstimator est(sim_params());
  const Log log = fly(f, est);
  EXPECT_EQ(est.counters().track_restarts, 0U);
  EXPECT_EQ(est.counters().reinitialisations, 0U);
  EXPECT_GE(est.counters().rejected_out_of_order, 6U);
  const Nanos start = first_tracking(log);
  for (const Cycle& c : log.cycles) {
    if (c.now < start + 100 * kMs) continue;
    EXPECT_EQ(c.est.health, EstimatorHealth::kTracking) << "at " << c.now;
  }
}

/// Worst velocity error while kTracking, cycles next to an impact aside.
double worst_tracking_velocity_error(const Log& log) {
  double worst = 0.0;
  for (const Cycle& c : log.cycles) {
    if (c.est.health != EstimatorHealth::kTracking || near_impact(log, c.now)) continue;
    worst = std::max(worst, (c.est.velocity_mps - c.v_true).norm());
  }
  return worst;
}

TEST(BallEstimatorTruth, NoTrackStartsFromSamplesAcrossAnImpact) {
  const Flight base = paddle_flights()[0];
  Nanos impact = 0;
  {
    BallEstimator est(sim_params());
    impact = fly(base, est).impacts.at(0);
  }
  // One frame 0.1 s before the first bounce, then nothing until 0.12 s after it (within
  // `lost_after_s` of each other).
  {
    Flight f = base;
    f.duration_s = 0.6;
    f.corrupt = [&](BallObservation& z) {
      const Nanos t = z.capture_stamp_ns;
      return (t >= impact - 100 * kMs && t < impact - 95 * kMs) || t >= impact + 120 * kMs;
    };
    BallEstimator est(sim_params());
    const Log log = fly(f, est);
    const double worst = worst_tracking_velocity_error(log);
    report("long_gap_worst_velocity_error_mps", worst);
    // Measured 0.426 (a fresh track's own noise); a track started across the bounce is off by
    // the bounce's velocity jump, about 5 m/s.
    EXPECT_LT(worst, 1.5 * 0.426);
    EXPECT_GE(first_tracking(log), impact + 120 * kMs + 10 * kMs + 10 * kMs) << "three new samples";
  }
  // Samples from just before the bounce on, at every phase of the frame clock, several seeds.
  double worst = 0.0;
  Nanos latest_start = 0;
  for (Nanos from = impact - 20 * kMs; from <= impact + 5 * kMs; from += kMs / 2) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      Flight f = base;
      f.duration_s = 0.6;
      f.seed = seed;
      f.corrupt = [&](BallObservation& z) { return z.capture_stamp_ns >= from; };
      BallEstimator est(sim_params());
      const Log log = fly(f, est);
      worst = std::max(worst, worst_tracking_velocity_error(log));
      latest_start = std::max(latest_start, first_tracking(log) - impact);
      EXPECT_EQ(est.counters().reinitialisations, 0U) << "from " << from << " seed " << seed;
    }
  }
  report("across_impact_worst_velocity_error_mps", worst);
  report("across_impact_latest_track_start_after_impact_s", hal::to_seconds(latest_start));
  EXPECT_LT(worst, 1.5 * 0.462);      // measured 0.462
  EXPECT_LE(latest_start, 60 * kMs);  // measured 40 ms
}

// --- Online restitution (estimator.hpp): the prior is sim_params()' 0.85 throughout. ---

/// A long juggle on the truth paddle; `hit_speed_mps` sets where the apex settles (the paddle
/// hits at a fixed speed, so the ball climbs to (1+e) u / (1-e) at the impact).
Flight juggle(double duration_s, double hit_speed_mps, std::function<double(std::size_t)> e) {
  Flight f = paddle_flights()[0];
  f.duration_s = duration_s;
  f.hit_speed_mps = hit_speed_mps;
  f.restitution = std::move(e);
  return f;
}

std::function<double(std::size_t)> constant(double e) {
  return [e](std::size_t) { return e; };
}

/// The estimator's restitution at the first cycle at or after `t`.
double restitution_at(const Log& log, Nanos t) {
  for (const Cycle& c : log.cycles) {
    if (c.now >= t) return c.est.restitution;
  }
  return log.cycles.back().est.restitution;
}

struct Measured {
  double worst_error = 0.0;
  std::uint32_t fewest_measured = 1U << 30;
};

/// Runs `f` over `seeds` seeds; the final estimate's worst error against `truth`.
Measured estimate_restitution(Flight f, const EstimatorParams& params, double truth, int seeds) {
  Measured m;
  for (int s = 1; s <= seeds; ++s) {
    f.seed = static_cast<std::uint64_t>(s);
    BallEstimator est(params);
    const Log log = fly(f, est);
    EXPECT_EQ(log.allocations, 0U);
    EXPECT_GE(log.impacts.size(), 15U) << "seed " << s << ": the juggle went on";
    EXPECT_TRUE(est.restitution_estimate().online);
    EXPECT_EQ(log.cycles.back().est.restitution, est.restitution());
    m.worst_error = std::max(m.worst_error, std::abs(est.restitution() - truth));
    m.fewest_measured = std::min(m.fewest_measured, est.restitution_learner().counters().measured);
  }
  return m;
}

TEST(BallEstimatorRestitution, FindsBallsUnlikeThePrior) {
  struct Case {
    const char* name;
    double e, hit_speed_mps;
  };
  for (const Case& c : {Case{"e070", 0.70, 0.45}, Case{"e092", 0.92, 0.12}}) {
    const Measured m =
        estimate_restitution(juggle(12.0, c.hit_speed_mps, constant(c.e)), sim_params(), c.e, 3);
    report(std::string("restitution_") + c.name + "_worst_error", m.worst_error);
    report(std::string("restitution_") + c.name + "_fewest_measured", m.fewest_measured);
    EXPECT_LT(m.worst_error, 0.02) << c.name;
    EXPECT_GE(m.fewest_measured, 10U) << c.name;
  }
}

TEST(BallEstimatorRestitution, HoldsUnderSlowNoisyLateSensing) {
  // About the realistic-sensing corner: 60 Hz, 40 ms latency, 5 mm noise, 5 % dropouts.
  Flight f = juggle(15.0, 0.4, constant(0.75));
  f.camera = Camera{62.5, 0.040, 0.005, 0.05};  // 62.5 Hz: a frame period on the 0.05 ms tick
  const Measured m = estimate_restitution(f, sim_params(), 0.75, 3);
  report("restitution_noisy_worst_error", m.worst_error);
  EXPECT_LT(m.worst_error, 0.03);
  EXPECT_GE(m.fewest_measured, 10U);
}

TEST(BallEstimatorRestitution, IgnoresOutlierBouncesAndSamples) {
  // Every fourth bounce is a dead one (an edge hit: e = 0.45) and every 37th frame is 0.3 m off.
  Flight f = juggle(15.0, 0.4, [](std::size_t i) { return i % 4 == 3 ? 0.45 : 0.80; });
  f.corrupt = [](BallObservation& z) {
    if (z.seq % 37 == 36) z.position_m.map().z() += 0.3F;
    return true;
  };
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    f.seed = seed;
    BallEstimator est(sim_params());
    const Log log = fly(f, est);
    EXPECT_GE(est.counters().rejected_outlier, 50U) << "the far samples were seen and gated";
    EXPECT_GE(est.restitution_learner().counters().measured, 15U);
    // A mean of the measurements would sit near 0.71; the median stays with the ball.
    EXPECT_NEAR(est.restitution(), 0.80, 0.03) << "seed " << seed;
    // A dead bounce does not move the estimate even right after it (nor does one far frame).
    for (std::size_t i = 6; i + 1 < log.impacts.size(); ++i) {
      EXPECT_NEAR(restitution_at(log, log.impacts[i + 1] - kMs), 0.80, 0.04)
          << "seed " << seed << " before impact " << i + 1;
    }
    EXPECT_EQ(log.allocations, 0U);
  }
}

TEST(BallEstimatorRestitution, FollowsABallWhoseRestitutionChanges) {
  constexpr std::size_t kSwitch = 12;  // impacts 0..11 at 0.85, then 0.70
  const Flight f = juggle(20.0, 0.4, [](std::size_t i) { return i < kSwitch ? 0.85 : 0.70; });
  std::size_t worst_lag = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    Flight g = f;
    g.seed = seed;
    BallEstimator est(sim_params());
    const Log log = fly(g, est);
    ASSERT_GE(log.impacts.size(), kSwitch + 12);
    EXPECT_NEAR(restitution_at(log, log.impacts[kSwitch]), 0.85, 0.02) << "seed " << seed;
    // Bounces after the switch until the estimate stays within 0.02 of the new ball.
    std::size_t settled = log.impacts.size();
    for (std::size_t i = log.impacts.size() - 1; i > kSwitch; --i) {
      if (std::abs(restitution_at(log, log.impacts[i] - kMs) - 0.70) > 0.02) break;
      settled = i;
    }
    worst_lag = std::max(worst_lag, settled - kSwitch);
    EXPECT_NEAR(est.restitution(), 0.70, 0.02) << "seed " << seed;
  }
  report("restitution_change_worst_lag_bounces", static_cast<double>(worst_lag));
  EXPECT_LE(worst_lag, 7U) << "half the window of 9, plus the bounce in flight";
}

TEST(BallEstimatorRestitution, OfflineOrOutOfBoundsKeepsThePrior) {
  const Flight f = juggle(8.0, 0.45, constant(0.70));
  EstimatorParams offline = sim_params();
  offline.restitution_online = false;
  BallEstimator a(offline);
  (void)fly(f, a);
  EXPECT_EQ(a.restitution(), 0.85);
  EXPECT_FALSE(a.restitution_estimate().online);
  EXPECT_EQ(a.restitution_learner().counters().measured, 0U);

  EstimatorParams bounded = sim_params();
  bounded.restitution_min = 0.75;  // a 0.70 ball is outside what this set-up believes possible
  BallEstimator b(bounded);
  (void)fly(f, b);
  EXPECT_EQ(b.restitution(), 0.85);
  EXPECT_GE(b.restitution_learner().counters().rejected, 8U);
  EXPECT_EQ(b.restitution_learner().counters().measured, 0U);
}

// --- Online drag (estimator.hpp): the prior is sim_params()' 0.1312 /m throughout. ---

/// The flights' drag measurements, in order (each increment of `drag_measured`).
std::vector<double> flight_drags(const Log& log) {
  std::vector<double> k;
  std::uint32_t seen = 0;
  for (const Cycle& c : log.cycles) {
    if (c.drag_measured != seen) {
      EXPECT_EQ(c.drag_measured, seen + 1) << "one flight measured at a time";
      seen = c.drag_measured;
      k.push_back(c.drag_last_per_m);
    }
  }
  return k;
}

struct DragStats {
  double bias = 0.0, rms = 0.0, worst_final = 0.0;
  std::uint32_t fewest = 1U << 30;
  int flights = 0;
};

/// A juggle of `f` over `seeds` seeds with a ball of drag `k`: the per-flight errors and the
/// final estimate's worst error.
DragStats estimate_drag(Flight f, double k, const EstimatorParams& params, int seeds) {
  DragStats d;
  double sum = 0.0, sq = 0.0;
  f.drag_per_m = k;
  for (int s = 1; s <= seeds; ++s) {
    f.seed = static_cast<std::uint64_t>(s);
    BallEstimator est(params);
    const Log log = fly(f, est);
    EXPECT_EQ(log.allocations, 0U);
    EXPECT_TRUE(est.drag_estimate().online) << "k " << k << " seed " << s;
    for (const double m : flight_drags(log)) {
      sum += m - k;
      sq += (m - k) * (m - k);
      ++d.flights;
    }
    d.fewest = std::min(d.fewest, est.drag_learner().counters().measured);
    d.worst_final = std::max(d.worst_final, std::abs(est.drag_per_m() - k));
  }
  d.bias = sum / std::max(d.flights, 1);
  d.rms = std::sqrt(sq / std::max(d.flights, 1));
  return d;
}

struct DragCase {
  const char* name;
  double k_per_m;
  double hit_speed_mps;  // flights of about 0.5 m with this ball
};
constexpr DragCase kDragBalls[] = {
    {"k0", 0.0, 0.25}, {"k0017", 0.017, 0.28}, {"k0131", 0.1312, 0.35}, {"k03", 0.3, 0.45}};

struct DragBounds {
  double bias, rms, final_error;
};

void check_drag(const char* camera_name, const Camera& camera, double duration_s,
                const DragBounds& bounds) {
  for (const DragCase& c : kDragBalls) {
    Flight f = juggle(duration_s, c.hit_speed_mps, constant(0.85));
    f.camera = camera;
    const DragStats d = estimate_drag(f, c.k_per_m, sim_params(), 3);
    const std::string key = std::string("drag_") + camera_name + "_" + c.name;
    report(key + "_flight_bias", d.bias);
    report(key + "_flight_rms", d.rms);
    report(key + "_final_worst_error", d.worst_final);
    report(key + "_fewest_measured", d.fewest);
    EXPECT_GE(d.fewest, 15U) << c.name << ": the juggle went on";
    EXPECT_LT(std::abs(d.bias), bounds.bias) << c.name;
    EXPECT_LT(d.rms, bounds.rms) << c.name;
    EXPECT_LT(d.worst_final, bounds.final_error) << c.name;
  }
}

// Bounds 1.5 x the worst measured over the four balls (the report lines), rounded up.
TEST(BallEstimatorDrag, MeasuresEachFlightAtAGoodCamera) {
  // 100 Hz, 1 mm noise, 20 ms latency, 2 % dropouts.
  // Measured: per-flight bias <= 0.0047 /m, rms <= 0.0253 /m, final error <= 0.0089 /m.
  check_drag("100hz_1mm", Camera{100.0, 0.020, 0.001, 0.02}, 15.0, {0.007, 0.038, 0.0135});
}

TEST(BallEstimatorDrag, MeasuresEachFlightAtASlowNoisyCamera) {
  // 62.5 Hz, 5 mm noise, 40 ms latency, 5 % dropouts (the realistic-sensing corner).
  // Measured: per-flight bias <= 0.0124 /m, rms <= 0.169 /m (one flight says little here),
  // final error <= 0.0418 /m (the weighted mean over the window).
  check_drag("62hz_5mm", Camera{62.5, 0.040, 0.005, 0.05}, 20.0, {0.019, 0.26, 0.063});
}

TEST(BallEstimatorDrag, ThePriorUntilThreeFlightsThenTheEstimate) {
  Flight f = juggle(10.0, 0.28, constant(0.85));
  f.drag_per_m = 0.017;
  BallEstimator est(sim_params());
  const Log log = fly(f, est);
  for (const Cycle& c : log.cycles) {
    if (c.drag_measured < 3) {
      EXPECT_EQ(c.drag_per_m, 0.1312) << "at " << c.now;
    }
  }
  EXPECT_TRUE(est.drag_estimate().online);
  EXPECT_NEAR(est.drag_per_m(), 0.017, 0.01);
  EXPECT_EQ(est.drag_learner().counters().rejected, 0U);
  EXPECT_EQ(log.allocations, 0U);
}

TEST(BallEstimatorDrag, ShortFlightsAreNotMeasured) {
  // A paddle hitting at 0.06 m/s: flights of about 0.15 s, under the 0.25 s a fit needs.
  Flight f = juggle(6.0, 0.06, constant(0.85));
  f.p0.z() = 0.55;  // dropped from 0.08 m above the face
  f.drag_per_m = 0.017;
  BallEstimator est(sim_params());
  const Log log = fly(f, est);
  EXPECT_GE(log.impacts.size(), 15U);
  EXPECT_GE(est.drag_learner().counters().flights_skipped, 10U);
  EXPECT_EQ(est.drag_learner().counters().measured, 0U);
  EXPECT_FALSE(est.drag_estimate().online);
  EXPECT_EQ(est.drag_per_m(), 0.1312);
}

TEST(BallEstimatorDrag, OutOfBoundsFlightsAreRejected) {
  // A ball of 0.3 /m where the set-up allows at most 0.2 /m.
  Flight f = juggle(10.0, 0.45, constant(0.85));
  f.drag_per_m = 0.3;
  EstimatorParams p = sim_params();
  p.drag_max = 0.2;
  BallEstimator est(p);
  (void)fly(f, est);
  EXPECT_GE(est.drag_learner().counters().rejected, 10U);
  EXPECT_LE(est.drag_learner().counters().measured, 2U) << "the odd noisy flight may pass";
  EXPECT_FALSE(est.drag_estimate().online);
  EXPECT_EQ(est.drag_per_m(), 0.1312);
}

TEST(BallEstimatorDrag, FlightsSpanningATrackerRestartAreDiscarded) {
  // The tracker restarts (seq from 0, stamps 5 s back) in the middle of every third flight.
  Flight f = juggle(10.0, 0.28, constant(0.85));
  f.drag_per_m = 0.017;
  Nanos shift = 0;
  std::uint32_t seq_base = 0;
  int restarts = 0;
  f.corrupt = [&](BallObservation& z) {
    const Nanos t = z.capture_stamp_ns;
    // Restart at 1.7 s, 3.4 s, ...: mid-flight for flights of about 0.55 s.
    if (t >= (restarts + 1) * 1'700 * kMs) {
      ++restarts;
      shift -= 5'000 * kMs;
      seq_base = z.seq;
    }
    z.capture_stamp_ns += shift;
    z.seq -= seq_base;
    return true;
  };
  BallEstimator est(sim_params());
  const Log log = fly(f, est);
  EXPECT_GE(est.counters().track_restarts, 4U);
  EXPECT_GE(est.drag_learner().counters().flights_skipped, 3U) << "the flights a restart cut";
  EXPECT_GE(est.drag_learner().counters().measured, 8U) << "the others";
  EXPECT_NEAR(est.drag_per_m(), 0.017, 0.015);
  EXPECT_EQ(log.allocations, 0U);
}

TEST(BallEstimatorDrag, OfflineKeepsThePrior) {
  Flight f = juggle(8.0, 0.28, constant(0.85));
  f.drag_per_m = 0.017;
  EstimatorParams p = sim_params();
  p.drag_online = false;
  BallEstimator est(p);
  (void)fly(f, est);
  EXPECT_EQ(est.drag_per_m(), 0.1312);
  EXPECT_FALSE(est.drag_estimate().online);
  EXPECT_EQ(est.drag_learner().counters().measured + est.drag_learner().counters().rejected +
                est.drag_learner().counters().flights_skipped,
            0U);
}

}  // namespace
}  // namespace juggler::core
