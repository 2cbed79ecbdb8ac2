// The simulated camera on its own, driven at 1 kHz like the arm does.
#include "juggler/sim/sim_camera.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "juggler/sim/sim_clock.hpp"

namespace juggler::sim {
namespace {

constexpr hal::Nanos kPeriodNs = 1'000'000;

Eigen::Vector3d ball_at(hal::Nanos t) {
  const double s = hal::to_seconds(t);
  return {1.0 + 0.1 * s, 0.2 * std::sin(s), 0.5 + 0.3 * std::cos(3 * s)};
}

struct Delivery {
  hal::Nanos delivered_ns;
  hal::BallObservation obs;
};

struct CameraRun {
  std::vector<Delivery> deliveries;
  CameraStats stats;
};

/// Runs the camera for `seconds` at 1 kHz, polling every step into a small span (so several
/// polls may be needed, exercising the queue), and records when each sample came out.
CameraRun run_camera(const CameraParams& p, std::uint64_t seed, double seconds) {
  SimClock clock;
  SimCamera cam(p, seed, clock);
  CameraRun out;
  std::array<hal::BallObservation, 2> buf{};
  const auto steps = static_cast<hal::Nanos>(seconds * 1000.0);
  for (hal::Nanos k = 0; k <= steps; ++k) {
    const hal::Nanos t = k * kPeriodNs;
    clock.set(t);
    cam.on_step(t, ball_at(t));
    int n = 0;
    while ((n = cam.poll(buf)) > 0) {
      for (int i = 0; i < n; ++i) out.deliveries.push_back({t, buf[static_cast<std::size_t>(i)]});
    }
  }
  out.stats = cam.stats();
  return out;
}

std::vector<Delivery> run(const CameraParams& p, std::uint64_t seed, double seconds) {
  return run_camera(p, seed, seconds).deliveries;
}

TEST(SimCamera, CapturesAtItsRateWithFixedLatency) {
  CameraParams p;
  p.rate_hz = 200.0;
  p.latency_s = 0.010;
  p.dropout_probability = 0.0;
  const auto d = run(p, 1, 10.0);
  // Captures at 0, 5, ..., 10000 ms; those after 9990 ms are still in flight.
  ASSERT_EQ(d.size(), 1999u);
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(d[i].obs.capture_stamp_ns, static_cast<hal::Nanos>(i) * 5 * kPeriodNs);
    EXPECT_EQ(d[i].delivered_ns - d[i].obs.capture_stamp_ns, 10 * kPeriodNs);
    EXPECT_EQ(d[i].obs.seq, static_cast<std::uint32_t>(i + 1));
  }
}

TEST(SimCamera, LatencyBetweenStepsDeliversAtTheNextStep) {
  CameraParams p;
  p.rate_hz = 60.0;  // 16.67 ms: captures land on the first step at or after each nominal time
  p.latency_s = 0.0125;
  p.dropout_probability = 0.0;
  const auto d = run(p, 1, 2.0);
  ASSERT_GT(d.size(), 100u);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const hal::Nanos nominal = hal::to_nanos(static_cast<double>(i) / 60.0);
    EXPECT_GE(d[i].obs.capture_stamp_ns, nominal);
    EXPECT_LT(d[i].obs.capture_stamp_ns, nominal + kPeriodNs);
    EXPECT_EQ(d[i].delivered_ns - d[i].obs.capture_stamp_ns, 13 * kPeriodNs);
  }
}

TEST(SimCamera, NoiseHasTheConfiguredSigma) {
  CameraParams p;
  p.noise_m = 0.002;
  p.dropout_probability = 0.0;
  p.latency_s = 0.0;
  const auto d = run(p, 7, 100.0);
  ASSERT_GT(d.size(), 19000u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  for (const Delivery& x : d) {
    const Eigen::Vector3d e = x.obs.position_m.eig() - ball_at(x.obs.capture_stamp_ns);
    sum += e;
    sq += e.cwiseProduct(e);
    EXPECT_FLOAT_EQ(x.obs.sigma_m, 0.002f);
  }
  const double n = static_cast<double>(d.size());
  for (int a = 0; a < 3; ++a) {
    const double mean = sum[a] / n;
    const double sd = std::sqrt(sq[a] / n - mean * mean);
    EXPECT_NEAR(sd, 0.002, 0.0002) << "axis " << a;
    EXPECT_NEAR(mean, 0.0, 0.0001) << "axis " << a;
  }
}

TEST(SimCamera, DropoutsLeaveSeqGapsAtTheConfiguredRate) {
  CameraParams p;
  p.dropout_probability = 0.1;
  const CameraRun r = run_camera(p, 3, 100.0);
  const std::vector<Delivery>& d = r.deliveries;
  const CameraStats& st = r.stats;
  const double fraction = static_cast<double>(st.dropped) / static_cast<double>(st.captures);
  EXPECT_NEAR(fraction, 0.1, 0.01);
  std::uint64_t gaps = 0;
  for (std::size_t i = 1; i < d.size(); ++i) {
    ASSERT_GT(d[i].obs.seq, d[i - 1].obs.seq);
    gaps += d[i].obs.seq - d[i - 1].obs.seq - 1;
  }
  gaps += d.front().obs.seq - 1;
  // Every missing seq is a dropped sample, except the tail still in flight (latency 10 ms at
  // 200 Hz: at most two).
  const std::uint64_t in_flight = st.captures - st.dropped - st.delivered;
  EXPECT_LE(in_flight, 2u);
  EXPECT_EQ(gaps + (st.captures - d.back().obs.seq), st.dropped + in_flight);
  EXPECT_GT(gaps, 1500u);
  EXPECT_EQ(st.delivered, d.size());
}

TEST(SimCamera, SameSeedSameSamplesOtherSeedOtherNoise) {
  CameraParams p;
  p.dropout_probability = 0.05;
  const auto a = run(p, 11, 5.0);
  const auto b = run(p, 11, 5.0);
  const auto c = run(p, 12, 5.0);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].obs.seq, b[i].obs.seq);
    EXPECT_EQ(a[i].obs.position_m.eig(), b[i].obs.position_m.eig());
  }
  EXPECT_NE(a.front().obs.position_m.eig(), c.front().obs.position_m.eig());
}

TEST(SimCamera, PerfectSensorIsExactAndImmediate) {
  CameraParams p;  // the paper's sensor: 20 Hz, no noise, no delay, nothing lost
  p.rate_hz = 20.0;
  p.noise_m = 0.0;
  p.latency_s = 0.0;
  p.dropout_probability = 0.0;
  const auto d = run(p, 1, 1.0);
  ASSERT_EQ(d.size(), 21u);
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(d[i].obs.capture_stamp_ns, static_cast<hal::Nanos>(i) * 50 * kPeriodNs);
    EXPECT_EQ(d[i].delivered_ns, d[i].obs.capture_stamp_ns);
    EXPECT_EQ(d[i].obs.position_m.eig(), ball_at(d[i].obs.capture_stamp_ns));
    EXPECT_EQ(d[i].obs.sigma_m, 0.0f);
  }
}

TEST(SimCamera, UnpolledSamplesQueueThenOverflowOldestFirst) {
  SimClock clock;
  CameraParams p;
  p.rate_hz = 1000.0;
  p.latency_s = 0.0;
  p.dropout_probability = 0.0;
  SimCamera cam(p, 1, clock);
  const std::size_t total = SimCamera::kCapacity + 10;
  for (std::size_t k = 0; k < total; ++k) {
    const auto t = static_cast<hal::Nanos>(k) * kPeriodNs;
    clock.set(t);
    cam.on_step(t, ball_at(t));
  }
  EXPECT_EQ(cam.stats().overflowed, 10u);
  std::array<hal::BallObservation, 4> buf{};
  ASSERT_EQ(cam.poll(buf), 4);
  EXPECT_EQ(buf[0].seq, 11u);  // the ten oldest were lost
  EXPECT_EQ(buf[3].seq, 14u);
  std::array<hal::BallObservation, 2000> all{};
  EXPECT_EQ(cam.poll(all), static_cast<int>(SimCamera::kCapacity - 4));
  EXPECT_EQ(cam.poll(all), 0);
}

TEST(SimCamera, RejectsImpossibleParameters) {
  SimClock clock;
  CameraParams p;
  p.rate_hz = 0.0;
  EXPECT_THROW(SimCamera(p, 1, clock), std::invalid_argument);
  p = CameraParams{};
  p.latency_s = -0.001;
  EXPECT_THROW(SimCamera(p, 1, clock), std::invalid_argument);
}

}  // namespace
}  // namespace juggler::sim
