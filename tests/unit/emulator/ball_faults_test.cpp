// The ball tracker's fault injection, on a synthetic 200 Hz stream.
#include "emulator/ball_faults.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <stdexcept>
#include <vector>

namespace juggler::emu {
namespace {

constexpr hal::Nanos kFrameNs = 5'000'000;  // 200 Hz

hal::BallObservation frame(std::uint32_t k) {
  hal::BallObservation o{};
  o.capture_stamp_ns = static_cast<hal::Nanos>(k) * kFrameNs;
  o.seq = k + 1;
  o.position_m.map() = Eigen::Vector3d(1.0 + 0.001 * k, 0.1, 0.5);
  o.sigma_m = 0.0015f;
  return o;
}

struct Out {
  std::uint32_t k;
  hal::BallObservation obs;
};

std::vector<Out> run(BallFaults& faults, std::uint32_t n) {
  std::vector<Out> out;
  for (std::uint32_t k = 0; k < n; ++k) {
    hal::BallObservation o = frame(k);
    if (faults.apply(o)) out.push_back({k, o});
  }
  return out;
}

TEST(BallFaults, NoneByDefault) {
  BallFaults f({}, 1);
  const auto out = run(f, 1000);
  ASSERT_EQ(out.size(), 1000u);
  for (const Out& o : out) {
    const auto clean = frame(o.k);
    EXPECT_EQ(o.obs.seq, clean.seq);
    EXPECT_EQ(o.obs.capture_stamp_ns, clean.capture_stamp_ns);
    EXPECT_EQ(o.obs.position_m.eig(), clean.position_m.eig());
  }
}

TEST(BallFaults, OutageSuppressesExactlyItsInterval) {
  BallFaultParams p;
  p.outage_at_s = 1.0;
  p.outage_s = 1.0;
  BallFaults f(p, 1);
  const auto out = run(f, 1000);  // 5 s
  EXPECT_EQ(out.size(), 800u);
  EXPECT_EQ(f.stats().suppressed_outage, 200u);
  for (const Out& o : out) EXPECT_TRUE(o.k < 200 || o.k >= 400) << o.k;
  // Sequence numbers jump over the gap, as a tracker that lost sight would show.
  EXPECT_EQ(out[200].obs.seq, 401u);
}

TEST(BallFaults, StuckRepeatsOnePositionWhileStampsGoOn) {
  BallFaultParams p;
  p.stuck_at_s = 0.5;
  p.stuck_s = 0.25;
  BallFaults f(p, 1);
  const auto out = run(f, 400);
  ASSERT_EQ(out.size(), 400u);
  const Eigen::Vector3d frozen = frame(100).position_m.eig();
  for (const Out& o : out) {
    EXPECT_EQ(o.obs.capture_stamp_ns, frame(o.k).capture_stamp_ns);
    if (o.k >= 100 && o.k < 150) {
      EXPECT_EQ(o.obs.position_m.eig(), frozen);
    } else {
      EXPECT_EQ(o.obs.position_m.eig(), frame(o.k).position_m.eig());
    }
  }
  EXPECT_EQ(f.stats().stuck, 50u);
}

TEST(BallFaults, OutliersAreOffByTheirDistanceAtTheirRate) {
  BallFaultParams p;
  p.outlier_probability = 0.05;
  p.outlier_m = 0.3;
  BallFaults f(p, 21);
  const auto out = run(f, 20'000);
  int outliers = 0;
  for (const Out& o : out) {
    const double off = (o.obs.position_m.eig() - frame(o.k).position_m.eig()).norm();
    if (off > 0.0) {
      EXPECT_NEAR(off, 0.3, 1e-9);
      ++outliers;
    }
  }
  EXPECT_EQ(static_cast<std::uint64_t>(outliers), f.stats().outliers);
  EXPECT_NEAR(outliers / 20'000.0, 0.05, 0.006);
}

TEST(BallFaults, OneStampGoesBackwards) {
  BallFaultParams p;
  p.backwards_at_s = 1.0;
  p.backwards_s = 0.05;
  BallFaults f(p, 1);
  const auto out = run(f, 400);
  int backwards = 0;
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].obs.capture_stamp_ns < out[i - 1].obs.capture_stamp_ns) {
      ++backwards;
      EXPECT_EQ(out[i].k, 200u);
      EXPECT_EQ(out[i].obs.capture_stamp_ns, out[i - 1].obs.capture_stamp_ns - 50'000'000);
    }
  }
  EXPECT_EQ(backwards, 1);
  EXPECT_EQ(f.stats().backwards, 1u);
}

TEST(BallFaults, RestartStartsSequenceAndStampsOver) {
  BallFaultParams p;
  p.restart_at_s = 2.0;
  BallFaults f(p, 1);
  const auto out = run(f, 800);
  ASSERT_EQ(out.size(), 800u);
  EXPECT_EQ(out[399].obs.seq, 400u);
  EXPECT_EQ(out[400].obs.seq, 1u);
  EXPECT_EQ(out[400].obs.capture_stamp_ns, 0);
  EXPECT_EQ(out[401].obs.seq, 2u);
  EXPECT_EQ(out[401].obs.capture_stamp_ns, kFrameNs);
  EXPECT_EQ(out[400].obs.position_m.eig(), frame(400).position_m.eig());
  EXPECT_EQ(f.stats().restarts, 1u);
}

TEST(BallFaults, RejectsBadParameters) {
  BallFaultParams p;
  p.outlier_probability = -0.1;
  EXPECT_THROW(BallFaults(p, 1), std::invalid_argument);
  p = {};
  p.outage_s = -1.0;
  EXPECT_THROW(BallFaults(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace juggler::emu
