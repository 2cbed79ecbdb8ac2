// The DDS ball source, ball publisher and state publisher with real Cyclone participants in this
// process, configured from the shipped loopback XML; the tracker ids it accepts and the interface
// it binds.
#include <dds/dds.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <ifaddrs.h>
#include <net/if.h>
#include <sys/socket.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/dds/ball_publisher.hpp"
#include "juggler/dds/ball_source.hpp"
#include "juggler/dds/domain.hpp"
#include "juggler/dds/state_publisher.hpp"
#include "juggler/dds/state_reader.hpp"
#include "juggler/dds/wire/juggler_state.h"
#include "juggler/platform/monotonic_clock.hpp"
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
    eventually(
        [&] {
          const int n = source.poll(buf);
          EXPECT_GE(n, 0);
          for (int i = 0; i < n; ++i) got.push_back(buf[i]);
          n_total += n;
          return processed() > before;
        },
        5.0);
    return n_total;
  }
  std::uint64_t processed() const {
    std::uint64_t n = 0;
    for (auto c : source.counters().by_verdict) n += c;
    return n;
  }
  DdsParams params;
  platform::MonotonicClock clock;
  DdsBallSource source;
  DdsBallPublisher publisher;
};

TEST(DdsBallSource, DeliversPublishedSamplesInOrderMappedOntoTheHalClock) {
  DdsParams p = loopback_params("deliver");
  p.tracker_id = 3;
  p.check.tracker_ids.ids[0] = 3;  // the reader accepts it
  Pair pair(p);                    // kEstimate: the tracker's clock is foreign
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
    EXPECT_GE(got.back().capture_stamp_ns, t) << k;
    EXPECT_LE(got.back().capture_stamp_ns, after_poll) << k;
  }
  for (std::uint32_t k = 8; k < 50; ++k) {
    EXPECT_EQ(got[k - 8].seq, k);
    EXPECT_DOUBLE_EQ(got[k - 8].position_m[0], 0.88 + 0.001 * k);
    EXPECT_FLOAT_EQ(got[k - 8].sigma_m, 0.003f);
    if (k > 8) {
      EXPECT_GT(got[k - 8].capture_stamp_ns, got[k - 9].capture_stamp_ns);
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
  pair.send_and_poll(ball(9, pair.clock.now()), got);  // duplicate
  pair.send_and_poll(ball(5, pair.clock.now()), got);  // out of order
  RawBallSample nan = ball(10, pair.clock.now());
  nan.position_m[0] = std::numeric_limits<double>::quiet_NaN();
  pair.send_and_poll(nan, got);  // non-finite
  RawBallSample far = ball(11, pair.clock.now());
  far.position_m[2] = 50.0;
  pair.send_and_poll(far, got);  // implausible
  // Stale: 300 ms old, yet newer than the last accepted sample (else it is a backwards stamp).
  std::this_thread::sleep_for(std::chrono::milliseconds(350));
  pair.send_and_poll(ball(12, pair.clock.now() - 300 * kMs), got);
  pair.send_and_poll(ball(13, pair.clock.now()), got);  // good again
  const SampleCounters& c = pair.source.counters();
  EXPECT_EQ(got.size(), 11u);
  EXPECT_EQ(got.back().seq, 13u);
  EXPECT_EQ(c.count(Verdict::kDuplicate), 1u);
  EXPECT_EQ(c.count(Verdict::kOutOfOrder), 1u);
  EXPECT_EQ(c.count(Verdict::kNonFinite), 1u);
  EXPECT_EQ(c.count(Verdict::kImplausible), 1u);
  EXPECT_EQ(c.count(Verdict::kStale), 1u);
  EXPECT_EQ(c.count(Verdict::kAccepted), 11u);
  for (const auto& o : got) EXPECT_TRUE(std::isfinite(o.position_m[0]));
}

TEST(DdsBallSource, DetectsATrackerRestartAndPassesItOn) {
  DdsParams p = loopback_params("restart");
  // The tracker stamps with our clock: every sample passes at once, the restart itself included
  // (with an estimated clock, samples written back to back may be held for clock sync or step).
  p.check.clock = TrackerClock::kSameAsHal;
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  source.configure();
  std::vector<hal::BallObservation> got;
  hal::BallObservation buf[16];
  auto drain = [&](std::size_t want) {
    return eventually(
        [&] {
          const int n = source.poll(buf);
          for (int i = 0; i < n; ++i) got.push_back(buf[i]);
          return got.size() >= want;
        },
        5.0);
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
  EXPECT_GT(got[200].capture_stamp_ns, got[199].capture_stamp_ns);
}

TEST(DdsBallSource, RejectsAndCountsAForeignPublisherOnTheSameTopicAndAcceptsTheConfiguredOne) {
  DdsParams p = loopback_params("foreign");
  p.check.clock = TrackerClock::kSameAsHal;  // every good sample passes at once
  ASSERT_EQ(p.check.tracker_ids.count, 1u);  // the default: tracker 1 alone
  ASSERT_EQ(p.check.tracker_ids.ids[0], 1u);
  Pair pair(p);  // the configured tracker, id 1
  DdsParams foreign_params = p;
  foreign_params.tracker_id = 99;  // same domain, same topic, another id
  DdsBallPublisher foreign(foreign_params);
  foreign.configure();
  ASSERT_TRUE(eventually([&] { return foreign.matched_readers() >= 1; }));
  ASSERT_TRUE(eventually([&] { return pair.source.matched_writers() >= 2; }));
  std::vector<hal::BallObservation> got;
  hal::BallObservation buf[8];
  auto drain_until = [&](std::uint64_t processed) {
    return eventually(
        [&] {
          const int n = pair.source.poll(buf);
          for (int i = 0; i < n; ++i) got.push_back(buf[i]);
          return pair.processed() >= processed;
        },
        5.0);
  };
  // Interleaved: the foreign one mimics the configured one's sequence numbers, with current
  // stamps and a ball somewhere else.
  for (std::uint32_t k = 0; k < 20; ++k) {
    ASSERT_TRUE(pair.publisher.publish(ball(k, pair.clock.now())));
    RawBallSample fake = ball(k, pair.clock.now());
    fake.position_m[0] = 0.5;
    ASSERT_TRUE(foreign.publish(fake));
    ASSERT_TRUE(drain_until(2 * (k + 1))) << k;
  }
  const SampleCounters& c = pair.source.counters();
  EXPECT_EQ(c.count(Verdict::kForeignTracker), 20u);
  EXPECT_EQ(c.count(Verdict::kAccepted), 20u);
  EXPECT_EQ(c.rejected(), 20u);
  EXPECT_EQ(c.new_tracks, 1u);
  ASSERT_EQ(got.size(), 20u);
  for (std::uint32_t k = 0; k < 20; ++k) {
    EXPECT_EQ(got[k].seq, k);
    EXPECT_DOUBLE_EQ(got[k].position_m[0], 0.88 + 0.001 * k);  // never the foreign ball
  }
  EXPECT_EQ(pair.source.filter().track(99), nullptr);
}

TEST(DdsBallSource, PollAllocatesNothing) {
  ASSERT_TRUE(core::alloc::hooked());
  ASSERT_TRUE(core::alloc::self_test());  // the guard counts, so a 0 below is not vacuous
  Pair pair(loopback_params("alloc"));    // estimated clock: the mapping runs too
  hal::BallObservation buf[8];
  std::size_t received = 0;
  std::uint64_t polls = 0;
  const std::uint64_t before = core::alloc::count();
  for (std::uint32_t k = 0; k < 300; ++k) {
    ASSERT_TRUE(pair.publisher.publish(ball(k, pair.clock.now())));
    const bool ok = eventually(
        [&] {
          int n;
          {
            core::alloc::Scope scope;  // only poll() is counted; the publisher is another party
            n = pair.source.poll(buf);
          }
          ++polls;
          received += static_cast<std::size_t>(n > 0 ? n : 0);
          return pair.processed() == k + 1;
        },
        5.0);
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
  platform::MonotonicClock clock;
  DdsBallSource source(loopback_params("unconfigured"), clock);
  hal::BallObservation buf[2];
  EXPECT_EQ(source.poll(buf), -1);
}

TEST(DdsBallSource, BindsTheConfiguredInterfaceAsCycloneReportsIt) {
  DdsParams p = loopback_params("bound");
  p.domain_id = 41;  // a domain of this test alone, so this configure creates it
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  source.configure();
  const std::string selected = selected_interfaces(41);
  EXPECT_NE(selected.find("lo (index "), std::string::npos) << selected;
  EXPECT_TRUE(names_interface(selected, "lo")) << selected;
  source.deactivate();
  EXPECT_EQ(selected_interfaces(41), "");
}

/// What configure() threw, one line; a test failure (and "") if it did not throw.
std::string configure_error(DdsBallSource& source) {
  try {
    source.configure();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "configure() should throw";
  return "";
}

TEST(DdsBallSource, ConfigureFailsWithOneLineNamingAnInterfaceThisMachineLacks) {
  DdsParams p = loopback_params("nosuch");
  p.network_interface = "nosuch0";
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  const std::string what = configure_error(source);
  EXPECT_EQ(what.rfind("dds.interface: no network interface nosuch0 on this machine", 0), 0u)
      << what;
  EXPECT_EQ(what.find('\n'), std::string::npos);
  EXPECT_EQ(source.poll(std::span<hal::BallObservation>{}), -1);  // nothing was opened
}

// An interface other than lo on this machine that Cyclone can bind (up, with an IPv4 address),
// or "" if it has none.
std::string other_interface() {
  std::string name;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return name;
  for (const ifaddrs* a = list; a != nullptr; a = a->ifa_next) {
    if (a->ifa_addr != nullptr && a->ifa_addr->sa_family == AF_INET && (a->ifa_flags & IFF_UP) &&
        !(a->ifa_flags & IFF_LOOPBACK)) {
      name = a->ifa_name;
      break;
    }
  }
  freeifaddrs(list);
  return name;
}

TEST(DdsBallSource, RefusesAnXmlThatMakesCycloneBindAnotherInterface) {
  // The placeholder is there, but not where the interface is chosen: the XML names another
  // interface itself. Cyclone binds that one; configure() must say so, not run on it.
  const std::string other = other_interface();
  ASSERT_FALSE(other.empty()) << "this test needs an interface besides lo that is up with an "
                                 "IPv4 address";
  const std::string xml_path = ::testing::TempDir() + "juggler_dds_wrong_interface.xml";
  {
    std::ofstream xml(xml_path);
    xml << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface name=\"" << other
        << "\"/></Interfaces></General><Discovery><Tag>${JUGGLER_DDS_INTERFACE}</Tag>"
        << "</Discovery></Domain></CycloneDDS>\n";
  }
  DdsParams p = loopback_params("wrongif");
  p.domain_id = 42;
  p.config_path = xml_path;
  p.network_interface = "lo";
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  const std::string what = configure_error(source);
  EXPECT_EQ(what.rfind("dds: Cyclone bound " + other + " (index ", 0), 0u) << what;
  EXPECT_NE(what.find("not the configured interface lo"), std::string::npos) << what;
  EXPECT_EQ(selected_interfaces(42), "");  // the domain was not kept
  std::remove(xml_path.c_str());
}

TEST(DdsBallSource, RefusesASecondUserOfADomainWithAnotherConfig) {
  DdsParams first = loopback_params("twice");
  first.domain_id = 43;
  platform::MonotonicClock clock;
  DdsBallSource a(first, clock);
  a.configure();
  DdsParams second = first;
  second.config_path = std::string(JUGGLER_SOURCE_DIR) + "/cfg/dds/network.xml";
  DdsBallSource b(second, clock);
  EXPECT_THROW(b.configure(), std::runtime_error);
  DdsBallSource c(first, clock);  // the same config shares the domain
  EXPECT_NO_THROW(c.configure());
}

TEST(DdsBallSource, ConfigureFailsWithAMessageForAMissingXml) {
  DdsParams p = loopback_params("noxml");
  p.config_path = "/nonexistent/cyclone.xml";
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  EXPECT_NE(configure_error(source).find("/nonexistent/cyclone.xml"), std::string::npos);
}

TEST(DdsStatePublisher, PublishesTheTelemetryAtItsRateAndTheRunsLastCycle) {
  // As the hil deployment's telemetry consumer: 1 s of a 1 kHz loop at 50 Hz is every 20th
  // cycle, and the end of the run adds the last one, so a monitor sees the final mode.
  DdsParams p = loopback_params("state_rate");
  p.state_rate_hz = 50.0;
  DdsStatePublisher publisher(p);
  publisher.configure();
  DdsStateReader reader(p);
  reader.configure();
  ASSERT_TRUE(eventually(
      [&] { return publisher.matched_readers() >= 1 && reader.matched_writers() >= 1; }));

  hal::TelemetryRow row{};
  for (std::uint32_t k = 0; k < 1000; ++k) {
    row.cycle.stamp_ns = 1'000'000'000 + static_cast<Nanos>(k) * kMs;
    row.cycle.seq = k;
    row.cycle.mode = k == 999 ? 6 : 3;  // STOP at the end
    publisher.consume(row);
  }
  publisher.finish();
  EXPECT_EQ(publisher.published(), 51u);
  EXPECT_EQ(publisher.failed(), 0u);

  std::vector<StateSample> got;
  StateSample batch[16];
  ASSERT_TRUE(eventually(
      [&] {
        const int n = reader.take(batch);
        if (n > 0) got.insert(got.end(), batch, batch + n);
        return got.size() >= 51;
      },
      5.0));
  ASSERT_EQ(got.size(), 51u);
  for (std::size_t i = 0; i < 50; ++i) {
    EXPECT_EQ(got[i].seq, 20 * i);
    EXPECT_EQ(got[i].stamp_ns, 1'000'000'000 + static_cast<Nanos>(20 * i) * kMs);
  }
  EXPECT_EQ(got[50].seq, 999u);
  EXPECT_EQ(got[50].mode, 6);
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
  rec.stamp_ns = 123'456'789;
  rec.seq = 42;
  rec.mode = 3;  // juggling
  rec.health = 1;
  rec.limit_flags = 5;
  rec.observations = 2;
  for (int j = 0; j < 7; ++j) {
    rec.q_rad.v[j] = 0.1 * j;
    rec.q_cmd_rad.v[j] = 0.1 * j + 0.01;
    rec.qd_cmd_rad_s.v[j] = -0.2 * j;
  }
  for (int i = 0; i < 3; ++i) {
    rec.ball_position_m.v[i] = 1.0 + i;
    rec.ball_velocity_mps.v[i] = -1.0 - i;
    rec.paddle_position_m.v[i] = 0.5 * i;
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
  ASSERT_TRUE(eventually(
      [&] {
        const dds_return_t n = dds_take(reader, ptrs + got, infos, 4 - static_cast<size_t>(got),
                                        4 - static_cast<uint32_t>(got));
        if (n > 0) got += n;
        return got >= 3;
      },
      5.0));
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

TEST(DdsParams, ReadsTrackerIdsAndRefusesBadOnes) {
  const DdsParams p = read_dds_params(YAML::Load("tracker_ids: [4, 7, 4000000000]\n"));
  ASSERT_EQ(p.check.tracker_ids.count, 3u);
  EXPECT_EQ(p.check.tracker_ids.ids[0], 4u);
  EXPECT_EQ(p.check.tracker_ids.ids[2], 4000000000u);
  EXPECT_EQ(read_dds_params(YAML::Node()).check.tracker_ids.count, 1u);  // default [1]
  EXPECT_EQ(read_dds_params(YAML::Node()).check.tracker_ids.ids[0], 1u);
  for (const char* bad :
       {"tracker_ids: []\n", "tracker_ids: 3\n", "tracker_ids: [1, 1]\n", "tracker_ids: [-1]\n",
        "tracker_ids: [1,2,3,4,5,6,7,8,9]\n", "interface: \"\"\n", "interface: \"a b\"\n",
        "interface: averyveryverylongname\n"}) {
    EXPECT_THROW((void)read_dds_params(YAML::Load(bad)), std::runtime_error) << bad;
  }
}

TEST(DdsParams, PutsTheInterfaceIntoEveryShippedXml) {
  for (const char* file : {"loopback.xml", "network.xml"}) {
    DdsParams p = loopback_params("xml");
    p.config_path = std::string(JUGGLER_SOURCE_DIR) + "/cfg/dds/" + file;
    p.network_interface = "eth7";  // need not exist for the text
    const std::string xml = load_cyclone_config(p);
    EXPECT_NE(xml.find("<NetworkInterface name=\"eth7\""), std::string::npos) << file;
    EXPECT_EQ(xml.find("${JUGGLER_DDS_INTERFACE"), std::string::npos) << file;
  }
  DdsParams p = loopback_params("xml");
  const std::string xml = load_cyclone_config(p);
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos);
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos);
}

TEST(DdsParams, RefusesAnXmlWithoutThePlaceholderNamingTheFile) {
  const std::string xml_path = ::testing::TempDir() + "juggler_dds_no_placeholder.xml";
  {
    std::ofstream xml(xml_path);
    // Spelt in a comment only: the juggler would have nowhere to put the interface.
    xml << "<!-- the interface goes in ${JUGGLER_DDS_INTERFACE} -->\n"
        << "<CycloneDDS><Domain Id=\"any\"><General><Interfaces><NetworkInterface "
           "name=\"${JUGGLER_DDS_INTERFACE:-eth0}\"/></Interfaces></General></Domain></"
           "CycloneDDS>\n";
  }
  DdsParams p = loopback_params("noplaceholder");
  p.config_path = xml_path;
  try {
    (void)load_cyclone_config(p);
    FAIL() << "should throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "dds.config: " + xml_path + " has no ${JUGGLER_DDS_INTERFACE} to put the interface lo in");
  }
  std::remove(xml_path.c_str());
  EXPECT_TRUE(has_interface_placeholder("<a n=\"${JUGGLER_DDS_INTERFACE}\"/>"));
  EXPECT_TRUE(has_interface_placeholder("<!-- x --><a n=\"${JUGGLER_DDS_INTERFACE}\"/>"));
  EXPECT_FALSE(has_interface_placeholder("<!-- ${JUGGLER_DDS_INTERFACE} --><a/>"));
  EXPECT_FALSE(has_interface_placeholder("<!-- <a n=\"${JUGGLER_DDS_INTERFACE}\"/>"));
}

TEST(DdsDomain, ReadsCycloneListOfSelectedInterfaces) {
  EXPECT_TRUE(names_interface("lo (index 1 priority 2)", "lo"));
  EXPECT_FALSE(names_interface("lo (index 1 priority 2)", "l"));
  EXPECT_FALSE(names_interface("lo (index 1 priority 2)", "eth0"));
  EXPECT_TRUE(names_interface("eth0 (index 2 priority 0), lo (index 1 priority 2)", "lo"));
  EXPECT_TRUE(names_interface("eth0 (index 2 priority 0), lo (index 1 priority 2)", "eth0"));
  EXPECT_FALSE(names_interface("eth0 (index 2 priority 0), lo (index 1 priority 2)", "eth1"));
  EXPECT_FALSE(names_interface("", "lo"));
}

}  // namespace
}  // namespace juggler::dds
