// juggler-dds-ball: the ball topic from the command line, for interoperability tests between
// processes and for the latency benchmark (bench/dds_latency.sh). Not part of the control loop.
//
//   pub  --topic T --count N [--period-us P] [--tracker ID] [--clock-offset-s X]
//        publishes N observations stamped with CLOCK_MONOTONIC + X, once a reader matched
//   sub  --topic T --expect N [--timeout-s S]
//        reads until N accepted or the timeout; prints the counters; exit 0 if N arrived
//   ping --topic T --pong-topic U [--duration-s S]
//        round trips through a `pong`: sends, waits for the echo, sends the next; prints per
//        second "rtt_us p50 p90 p99 max cnt" and the total
//   pong --topic T --pong-topic U [--duration-s S]
//        echoes every observation from T onto U, capture stamp and sequence unchanged
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "juggler/dds/ball_publisher.hpp"
#include "juggler/dds/ball_source.hpp"
#include "juggler/platform/monotonic_clock.hpp"

namespace {

namespace hal = juggler::hal;

using juggler::dds::DdsBallPublisher;
using juggler::dds::DdsBallSource;
using juggler::dds::DdsParams;

using juggler::dds::RawBallSample;
using juggler::dds::Verdict;
using juggler::hal::BallObservation;
using juggler::hal::Nanos;
using juggler::platform::MonotonicClock;

constexpr Nanos kSecond = hal::kNanosPerSecond;

bool wait_matched(auto&& count, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (count() == 0) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void print_counters(const DdsBallSource& s) {
  const auto& c = s.counters();
  std::printf("counters");
  for (std::size_t i = 0; i < c.by_verdict.size(); ++i) {
    std::printf(" %s=%llu", juggler::dds::to_string(static_cast<Verdict>(i)),
                static_cast<unsigned long long>(c.by_verdict[i]));
  }
  std::printf(" invalid=%llu\n", static_cast<unsigned long long>(c.invalid));
}

struct Stats {
  std::vector<Nanos> v;
  Nanos pct(double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const auto k = static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5);
    return v[k];
  }
};

void print_rtt(const char* label, Stats& s) {
  if (s.v.empty()) return;
  const double p50 = hal::to_micros(s.pct(0.5)), p90 = hal::to_micros(s.pct(0.9));
  const double p99 = hal::to_micros(s.pct(0.99)), mx = hal::to_micros(s.v.back());
  std::printf("%s rtt_us p50 %.3f p90 %.3f p99 %.3f max %.3f cnt %zu\n", label, p50, p90, p99, mx,
              s.v.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-dds-ball: publish, read, ping or echo the DDS ball topic"};
  DdsParams params;
  std::string mode;
  std::string pong_topic = "juggler/bench/pong";
  std::uint32_t count = 100, expect = 100;
  double period_us = 1000, timeout_s = 10, duration_s = 10, clock_offset_s = 0;
  app.add_option("mode", mode, "pub | sub | ping | pong")->required();
  app.add_option("--topic", params.ball_topic, "ball topic");
  app.add_option("--pong-topic", pong_topic, "echo topic (ping, pong)");
  app.add_option("--domain", params.domain_id, "DDS domain");
  app.add_option("--config", params.config_path, "Cyclone XML (with ${JUGGLER_DDS_INTERFACE})");
  app.add_option("--interface", params.network_interface, "network interface put into the XML");
  app.add_option("--tracker", params.tracker_id,
                 "tracker id (pub: written as; sub: the one accepted)");
  app.add_option("--count", count, "samples to publish (pub)");
  app.add_option("--period-us", period_us, "publishing period (pub)");
  app.add_option("--clock-offset-s", clock_offset_s, "added to the capture stamps (pub)");
  app.add_option("--expect", expect, "samples to receive (sub)");
  app.add_option("--timeout-s", timeout_s, "give up after (sub, matching)");
  app.add_option("--duration-s", duration_s, "run time (ping, pong)");
  CLI11_PARSE(app, argc, argv);
  params.check.tracker_ids.ids[0] = params.tracker_id;
  params.check.tracker_ids.count = 1;

  MonotonicClock clock;
  BallObservation buf[32];
  try {
    if (mode == "pub") {
      DdsBallPublisher pub(params);
      pub.configure();
      if (!wait_matched([&] { return pub.matched_readers(); }, timeout_s)) {
        std::fprintf(stderr, "pub: no reader matched within %.1f s\n", timeout_s);
        return 1;
      }
      // The writer can see the reader before the reader has seen the writer; best-effort samples
      // sent in between are dropped. Give discovery both ways a moment.
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      const auto offset = hal::to_nanos(clock_offset_s);
      const auto period = std::chrono::nanoseconds(static_cast<Nanos>(period_us * 1e3));
      auto next = std::chrono::steady_clock::now();
      for (std::uint32_t k = 0; k < count; ++k) {
        RawBallSample s{0, clock.now() + offset, k, {0.88, 0.0, 1.0 + 1e-3 * k}, 0.002f};
        if (!pub.publish(s)) return 2;
        next += period;
        std::this_thread::sleep_until(next);
      }
      // Let the last samples leave before the participant goes.
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::printf("published %llu\n", static_cast<unsigned long long>(pub.published()));
      return 0;
    }
    if (mode == "sub") {
      DdsBallSource src(params, clock);
      src.configure();
      std::uint64_t got = 0;
      const Nanos end = clock.now() + hal::to_nanos(timeout_s);
      while (got < expect && clock.now() < end) {
        if (!src.wait(10'000'000)) continue;
        const int n = src.poll(buf);
        if (n < 0) return 2;
        got += static_cast<std::uint64_t>(n);
      }
      std::printf("received %llu\n", static_cast<unsigned long long>(got));
      print_counters(src);
      return got >= expect ? 0 : 1;
    }
    if (mode == "ping" || mode == "pong") {
      // Stamps pass through unchanged: both ends read CLOCK_MONOTONIC; no age limit matters here.
      params.check.clock = juggler::dds::TrackerClock::kSameAsHal;
      params.check.max_age_ns = 10 * kSecond;
      DdsParams out = params;
      DdsParams in = params;
      if (mode == "ping") {
        in.ball_topic = pong_topic;
      } else {
        out.ball_topic = pong_topic;
      }
      // Ping writes as tracker 1 and reads the echo from tracker 2; pong the other way round.
      out.tracker_id = mode == "ping" ? 1 : 2;
      in.check.tracker_ids.ids[0] = mode == "ping" ? 2 : 1;
      DdsBallSource src(in, clock);
      DdsBallPublisher pub(out);
      src.configure();
      pub.configure();
      const Nanos end = clock.now() + hal::to_nanos(duration_s);
      if (mode == "pong") {
        std::uint64_t echoed = 0;
        while (clock.now() < end) {
          if (!src.wait(10'000'000)) continue;
          const int n = src.poll(buf);
          for (int i = 0; i < n; ++i) {
            const BallObservation& o = buf[i];
            echoed += pub.publish(RawBallSample{0,
                                                o.capture_stamp_ns,
                                                o.seq,
                                                {o.position_m[0], o.position_m[1], o.position_m[2]},
                                                o.sigma_m});
          }
        }
        std::printf("echoed %llu\n", static_cast<unsigned long long>(echoed));
        print_counters(src);
        return 0;
      }
      if (!wait_matched([&] { return pub.matched_readers(); }, timeout_s) ||
          !wait_matched([&] { return src.matched_writers(); }, timeout_s)) {
        std::fprintf(stderr, "ping: no pong matched within %.1f s\n", timeout_s);
        return 1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(200));  // both directions settled
      Stats second, total;
      std::uint32_t seq = 0;
      std::uint64_t lost = 0;
      Nanos second_end = clock.now() + kSecond;
      while (clock.now() < end) {
        const Nanos t0 = clock.now();
        if (!pub.publish(RawBallSample{0, t0, seq, {0.88, 0.0, 1.0}, 0.002f})) return 2;
        bool back = false;
        while (!back && clock.now() - t0 < 100'000'000) {  // a lost ping: give up after 100 ms
          if (!src.wait(100'000'000)) continue;
          const int n = src.poll(buf);
          const Nanos t1 = clock.now();
          for (int i = 0; i < n; ++i) {
            if (buf[i].seq == seq) {
              back = true;
              second.v.push_back(t1 - buf[i].capture_stamp_ns);
              total.v.push_back(t1 - buf[i].capture_stamp_ns);
            }
          }
        }
        lost += !back;
        ++seq;
        if (clock.now() >= second_end) {
          print_rtt("second", second);
          second.v.clear();
          second_end += kSecond;
        }
      }
      print_rtt("total", total);
      std::printf("lost %llu\n", static_cast<unsigned long long>(lost));
      return 0;
    }
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-dds-ball: %s\n", e.what());
    return 2;
  }
}
