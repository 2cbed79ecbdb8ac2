// The DDS ball source, ball publisher and state publisher with real Cyclone participants in this
// process, configured from the shipped loopback XML.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/dds/ball_publisher.hpp"
#include "juggler/dds/ball_source.hpp"
#include "juggler/dds/state_publisher.hpp"
#include "juggler/dds/wire/juggler_state.h"
#include "support.hpp"

namespace juggler::dds {
namespace {

using testing::eventually;
using testing::loopback_params;

constexpr Nanos kMs = 1'000'000;

RawBallSample ball(std::uint32_t seq, Nanos capture_ns) {
  return RawBallSample{0, capture_ns, seq, {0.88 + 0.001 * seq, -0.02, 1.0}, 0.003f};
}

struct Pair {
  explicit Pair(DdsParams p) : params(std::move(p)), source(params, clock), publisher(params) {
    source.configure();
    publisher.configure();
    // Same process: the match is local, but give discovery its moment anyway.
    EXPECT_TRUE(eventually([&] { return publisher.matched_readers() >= 1; }));
  }
  /// Publishes one sample and polls until the source has processed it (accepted or not).
  int send_and_poll(const RawBallSample& s, std::vector<hal::BallObservation>& got) {
    const std::uint64_t before = processed();
    EXPECT_TRUE(publisher.publish(s));
    hal::BallObservation buf[8];
    int n_total = 0;
    eventually([&] {
      const int n = source.poll(buf);
      EXPECT_GE(n, 0);
      for (int i = 0; i < n; ++i) got.push_back(buf[i]);
      n_total += n;
      return processed() > before;
    }, 5.0);
    return n_total;
  }
  std::uint64_t processed() const {
    std::uint64_t n = 0;
    for (auto c : source.counters().by_verdict) n += c;
    return n;
  }
  DdsParams params;
  MonotonicClock clock;
  DdsBallSource source;
  DdsBallPublisher publisher;
};

TEST(DdsBallSource, DeliversPublishedSamplesInOrderMappedOntoTheHalClock) {
  DdsParams p = loopback_params("deliver");
  p.tracker_id = 3;
  Pair pair(p);  // kEstimate: the tracker's clock is foreign
  const Nanos tracker_ahead_ns = 1234 * hal::kNanosPerSecond;  // the tracker's clock, not ours
  std::vector<Nanos> true_capture;
  std::vector<hal::BallObservation> got;
  for (std::uint32_t k = 0; k < 50; ++k) {
    const Nanos t = pair.clock.now();
    true_capture.push_back(t);
    pair.send_and_poll(ball(k, t + tracker_ahead_ns), got);
    const Nanos after_poll = pair.clock.now();
    if (k < 8) {  // held back while the clock estimate locks (clock_sync_samples)
      ASSERT_EQ(got.size(), 0u);
      continue;
    }
    ASSERT_EQ(got.size(), k - 7u);
    // Never before the true capture time (the offset is a minimum over real delays), never after
    // it was received.
    EXPECT_GE(got.back().capture_stamp, t) << k;
    EXPECT_LE(got.back().capture_stamp, after_poll) << k;
  }
  for (std::uint32_t k = 8; k < 50; ++k) {
    EXPECT_EQ(got[k - 8].seq, k);
    EXPECT_DOUBLE_EQ(got[k - 8].position[0], 0.88 + 0.001 * k);
    EXPECT_FLOAT_EQ(got[k - 8].sigma_m, 0.003f);
    if (k > 8) {
      EXPECT_GT(got[k - 8].capture_stamp, got[k - 9].capture_stamp);
    }
  }
  const SampleCounters& c = pair.source.counters();
  EXPECT_EQ(c.count(Verdict::kAccepted), 42u);
  EXPECT_EQ(c.count(Verdict::kClockSync), 8u);
  EXPECT_EQ(c.rejected(), 0u);
  EXPECT_EQ(c.new_tracks, 1u);
  ASSERT_NE(pair.source.filter().track(3), nullptr);  // the publisher's tracker id came through
  // Diagnostics keep the raw stamp and the receive time.
  EXPECT_EQ(c.last_raw_capture_ns, true_capture.back() + tracker_ahead_ns);
  EXPECT_GE(c.last_receive_ns, true_capture.back());
}

TEST(DdsBallSource, RejectsAndCountsBadSamplesArrivingOverDds) {
  DdsParams p = loopback_params("reject");
  p.check.clock = TrackerClock::kSameAsHal;  // so a stale stamp is visible from the first sample
  Pair pair(p);
  std::vector<hal::BallObservation> got;
  for (std::uint32_t k = 0; k < 10; ++k) pair.send_and_poll(ball(k, pair.clock.now()), got);
  ASSERT_EQ(got.size(), 10u);
  pair.send_and_poll(ball(9, pair.clock.now()), got);                // duplicate
  pair.send_and_poll(ball(5, pair.clock.now()), got);                // out of order
  RawBallSample nan = ball(10, pair.clock.now());
  nan.position_m[0] = std::numeric_limits<double>::quiet_NaN();
  pair.send_and_poll(nan, got);                                      // non-finite
  RawBallSample far = ball(11, pair.clock.now());
  far.position_m[2] = 50.0;
  pair.send_and_poll(far, got);                                      // implausible
  // Stale: 300 ms old, yet newer than the last accepted sample (else it is a backwards stamp).
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  pair.send_and_poll(ball(12, pair.clock.now() - 300 * kMs), got);
  pair.send_and_poll(ball(13, pair.clock.now()), got);               // good again
  const SampleCounters& c = pair.source.counters();
  EXPECT_EQ(got.size(), 11u);
  EXPECT_EQ(got.back().seq, 13u);
  EXPECT_EQ(c.count(Verdict::kDuplicate), 1u);
  EXPECT_EQ(c.count(Verdict::kOutOfOrder), 1u);
  EXPECT_EQ(c.count(Verdict::kNonFinite), 1u);
  EXPECT_EQ(c.count(Verdict::kImplausible), 1u);
  EXPECT_EQ(c.count(Verdict::kStale), 1u);
  EXPECT_EQ(c.count(Verdict::kAccepted), 11u);
  for (const auto& o : got) EXPECT_TRUE(std::isfinite(o.position[0]));
}

TEST(DdsBallSource, DetectsATrackerRestartAndPassesItOn) {
  DdsParams p = loopback_params("restart");
  // The tracker stamps with our clock: every sample passes at once, the restart itself included
  // (with an estimated clock, samples written back to back may be held for clock sync or step).
  p.check.clock = TrackerClock::kSameAsHal;
  MonotonicClock clock;
  DdsBallSource source(p, clock);
  source.configure();
  std::vector<hal::BallObservation> got;
  hal::BallObservation buf[16];
  auto drain = [&](std::size_t want) {
    return eventually([&] {
      const int n = source.poll(buf);
      for (int i = 0; i < n; ++i) got.push_back(buf[i]);
      return got.size() >= want;
    }, 5.0);
  };
  {
    DdsBallPublisher first(p);
    first.configure();
    ASSERT_TRUE(eventually([&] { return first.matched_readers() >= 1; }));
    for (std::uint32_t k = 0; k < 200; ++k) {
      ASSERT_TRUE(first.publish(ball(k, clock.now())));
      if (k % 8 == 7) {
        ASSERT_TRUE(drain(k + 1));
      }
    }
  }  // the tracker process goes away
  ASSERT_EQ(got.size(), 200u);
  DdsBallPublisher second(p);  // ...and comes back with the same id, counting from 0
  second.configure();
  ASSERT_TRUE(eventually([&] { return second.matched_readers() >= 1; }));
  for (std::uint32_t k = 0; k < 5; ++k) ASSERT_TRUE(second.publish(ball(k, clock.now())));
  ASSERT_TRUE(drain(205));
  EXPECT_EQ(source.counters().count(Verdict::kRestart), 1u);
  EXPECT_EQ(source.counters().restarts, 1u);
  EXPECT_EQ(source.counters().rejected(), 0u);
  EXPECT_EQ(got[200].seq, 0u);
  EXPECT_EQ(got[204].seq, 4u);
  EXPECT_GT(got[200].capture_stamp, got[199].capture_stamp);
}

TEST(DdsBallSource, PollAllocatesNothing) {
  ASSERT_TRUE(core::alloc::hooked());
  ASSERT_TRUE(core::alloc::self_test());  // the guard counts, so a 0 below is not vacuous
  Pair pair(loopback_params("alloc"));  // estimated clock: the mapping runs too
  hal::BallObservation buf[8];
  std::size_t received = 0;
  std::uint64_t polls = 0;
  const std::uint64_t before = core::alloc::count();
  for (std::uint32_t k = 0; k < 300; ++k) {
    ASSERT_TRUE(pair.publisher.publish(ball(k, pair.clock.now())));
    const bool ok = eventually([&] {
      int n;
      {
        core::alloc::Scope scope;  // only poll() is counted; the publisher is another party
        n = pair.source.poll(buf);
      }
      ++polls;
      received += static_cast<std::size_t>(n > 0 ? n : 0);
      return pair.processed() == k + 1;
    }, 5.0);
    ASSERT_TRUE(ok) << k;
  }
  // Empty polls too.
  for (int k = 0; k < 100; ++k) {
    core::alloc::Scope scope;
    EXPECT_EQ(pair.source.poll(buf), 0);
  }
  EXPECT_EQ(core::alloc::count() - before, 0u);
  // All but those held back for the clock lock (and any clock step) came out of poll().
  EXPECT_EQ(received, pair.source.counters().count(Verdict::kAccepted));
  EXPECT_GE(received, 250u);
  EXPECT_EQ(pair.source.counters().rejected(), 0u);
  EXPECT_GE(polls, 300u);
}

TEST(DdsBallPublisher, PublishAllocatesNothingOnceTheInstanceIsRegistered) {
  ASSERT_TRUE(core::alloc::self_test());
  DdsParams p = loopback_params("puballoc");
  DdsBallPublisher publisher(p);
  publisher.configure();
  // Warm up (first writes may size the writer's buffers), then count.
  for (std::uint32_t k = 0; k < 10; ++k) ASSERT_TRUE(publisher.publish(ball(k, 1)));
  const std::uint64_t before = core::alloc::count();
  {
    core::alloc::Scope scope;
    for (std::uint32_t k = 10; k < 1010; ++k) ASSERT_TRUE(publisher.publish(ball(k, 1)));
  }
  EXPECT_EQ(core::alloc::count() - before, 0u);
  EXPECT_EQ(publisher.published(), 1010u);
}

TEST(DdsBallSource, PollBeforeConfigureIsATransportFault) {
  MonotonicClock clock;
  DdsBallSource source(loopback_params("unconfigured"), clock);
  hal::BallObservation buf[2];
  EXPECT_EQ(source.poll(buf), -1);
}

TEST(DdsBallSource, ConfigureFailsWithAMessageForAMissingXml) {
  DdsParams p = loopback_params("noxml");
  p.config_path = "/nonexistent/cyclone.xml";
  MonotonicClock clock;
  DdsBallSource source(p, clock);
  try {
    source.configure();
    FAIL() << "configure() should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cyclone.xml"), std::string::npos);
  }
}

TEST(DdsStatePublisher, RoundTripsACycleRecord) {
  DdsParams p = loopback_params("state");
  DdsStatePublisher publisher(p);
  publisher.configure();
  // A plain Cyclone reader, as a monitor would use.
  const dds_entity_t participant = dds_create_participant(p.domain_id, nullptr, nullptr);
  ASSERT_GT(participant, 0);
  const dds_entity_t topic = dds_create_topic(participant, &juggler_dds_wire_JugglerState_desc,
                                              p.state_topic.c_str(), nullptr, nullptr);
  ASSERT_GT(topic, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, nullptr);
  dds_delete_qos(qos);
  ASSERT_GT(reader, 0);
  ASSERT_TRUE(eventually([&] { return publisher.matched_readers() >= 1; }));

  hal::CycleRecord rec{};
  rec.stamp = 123'456'789;
  rec.seq = 42;
  rec.mode = 3;  // juggling
  rec.health = 1;
  rec.limit_flags = 5;
  rec.observations = 2;
  for (int j = 0; j < 7; ++j) {
    rec.q.v[j] = 0.1 * j;
    rec.q_cmd.v[j] = 0.1 * j + 0.01;
    rec.qd_cmd.v[j] = -0.2 * j;
  }
  for (int i = 0; i < 3; ++i) {
    rec.ball_position.v[i] = 1.0 + i;
    rec.ball_velocity.v[i] = -1.0 - i;
    rec.paddle_position.v[i] = 0.5 * i;
    rec.paddle_normal.v[i] = i == 2 ? 1.0 : 0.0;
  }
  rec.impacts = 17;
  rec.faults = 0x21;
  rec.compute_ns = 4321;
  for (std::uint32_t k = 0; k < 3; ++k) {
    rec.seq = 42 + k;
    publisher.publish(rec);
  }
  EXPECT_EQ(publisher.published(), 3u);

  juggler_dds_wire_JugglerState samples[4]{};
  void* ptrs[4] = {&samples[0], &samples[1], &samples[2], &samples[3]};
  dds_sample_info_t infos[4];
  int got = 0;
  ASSERT_TRUE(eventually([&] {
    const dds_return_t n = dds_take(reader, ptrs + got, infos, 4 - static_cast<size_t>(got),
                                    4 - static_cast<uint32_t>(got));
    if (n > 0) got += n;
    return got >= 3;
  }, 5.0));
  for (int k = 0; k < 3; ++k) {
    const auto& s = samples[k];
    EXPECT_EQ(s.seq, 42u + static_cast<std::uint32_t>(k));
    EXPECT_EQ(s.stamp_ns, 123'456'789);
    EXPECT_EQ(s.mode, 3);
    EXPECT_EQ(s.estimator_health, 1);
    EXPECT_EQ(s.limit_flags, 5);
    EXPECT_EQ(s.observations, 2);
    EXPECT_DOUBLE_EQ(s.q_rad[6], 0.6);
    EXPECT_DOUBLE_EQ(s.q_cmd_rad[6], 0.61);
    EXPECT_DOUBLE_EQ(s.qd_cmd_rad_s[3], -0.6000000000000001);
    EXPECT_DOUBLE_EQ(s.ball_position_m[2], 3.0);
    EXPECT_DOUBLE_EQ(s.ball_velocity_mps[1], -2.0);
    EXPECT_DOUBLE_EQ(s.paddle_position_m[1], 0.5);
    EXPECT_DOUBLE_EQ(s.paddle_normal[2], 1.0);
    EXPECT_EQ(s.impacts, 17u);
    EXPECT_EQ(s.fault_bits, 0x21u);
    EXPECT_EQ(s.compute_ns, 4321);
  }
  dds_delete(participant);
}

TEST(DdsParams, ReadsTheYamlSectionAndRejectsUnknownKeys) {
  const YAML::Node node = YAML::Load(
      "domain: 7\nconfig: /etc/cyclone.xml\ninterface: eth1\nball_topic: lab/ball\n"
      "reader_depth: 8\nmax_age_s: 0.05\ntracker_clock: same_as_hal\nrestart_min_jump: 10\n");
  const DdsParams p = read_dds_params(node);
  EXPECT_EQ(p.domain_id, 7u);
  EXPECT_EQ(p.config_path, "/etc/cyclone.xml");
  EXPECT_EQ(p.network_interface, "eth1");
  EXPECT_EQ(p.ball_topic, "lab/ball");
  EXPECT_EQ(p.state_topic, "juggler/state");  // default kept
  EXPECT_EQ(p.reader_depth, 8u);
  EXPECT_EQ(p.check.max_age_ns, 50 * kMs);
  EXPECT_EQ(p.check.clock, TrackerClock::kSameAsHal);
  EXPECT_EQ(p.check.restart_min_jump, 10u);
  EXPECT_THROW((void)read_dds_params(YAML::Load("domian: 1\n")), std::runtime_error);
  EXPECT_THROW((void)read_dds_params(YAML::Load("domain: 999\n")), std::runtime_error);
  EXPECT_THROW((void)read_dds_params(YAML::Load("tracker_clock: gps\n")), std::runtime_error);
  EXPECT_THROW((void)read_dds_params(YAML::Load("max_age_s: -1\n")), std::runtime_error);
}

TEST(DdsParams, PutsTheInterfaceIntoTheShippedXml) {
  DdsParams p = loopback_params("xml");
  p.network_interface = "eth7";
  const std::string xml = load_cyclone_config(p);
  EXPECT_NE(xml.find("<NetworkInterface name=\"eth7\"/>"), std::string::npos);
  EXPECT_EQ(xml.find("${JUGGLER_DDS_INTERFACE"), std::string::npos);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
}

}  // namespace
}  // namespace juggler::dds
