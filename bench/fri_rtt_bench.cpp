// FRI round trip on loopback against a plain UDP ping-pong of the same datagram sizes, interleaved
// in one run (same process, same machine state).
//
// Three threads in one process, real UDP sockets on 127.0.0.1:
//   robot  (main): every period P, at t_k: FriServer::poll_answers() then send_monitor() (the
//                  emulator's pattern); at t_k + P/2: drain the UDP echo of the previous ping, then
//                  send the next ping. So the two exchanges alternate every half period and never
//                  overlap while a round trip stays under P/2.
//   client:        FriClient::await_state() + send() (the juggler loop's arm calls, answering with
//                  the interpolator's position), waiting in ppoll on the client's socket;
//   echo:          a plain UdpSocket: wait_readable() (ppoll), receive(), send_to() a reply of
//                  the FRI command message's size.
// The client and echo threads are pinned to the same CPU (the last one; the robot thread to the
// first), so both answers see the same CPU and wake-up path and only the FRI work differs. (One
// thread answering both couples them: a late FRI answer delays the next echo, and vice versa.)
// Both round trips are timed the same way, on the robot side: from the clock read just before the
// datagram is sent to the kernel's receive stamp (SO_TIMESTAMPNS) of the answer, the definition
// FriServer::answer_latency() uses. Both go through the same fixed-bin LatencyHistogram (1 us
// bins), so both medians and p99s are bin upper edges. Only the FRI session's COMMANDING_ACTIVE
// part is counted: the UDP pings start when the session gets there, and the FRI answers before that
// are taken out of the server's histogram (histogram at entry subtracted from the final one). Both
// sides count only answers back within one period (FRI: before the next monitoring message, the
// server's on-time rule; UDP: before the next ping); the rest is reported as "> 1 period". The
// server's quality thresholds are relaxed so that a loaded machine does not end commanding: this
// measures the round trip in COMMANDING_ACTIVE with full-size answers, not the quality model. The
// difference between the two columns is the FRI work on the client side (drain, decode, session
// rules, encode) and the larger send on the robot side; the kernel path is the same.
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <iterator>
#include <stdexcept>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/fri/send_period.hpp"
#include "juggler/fri/udp.hpp"
#include "juggler/hal/latency_histogram.hpp"
#include "juggler/platform/monotonic_clock.hpp"

namespace {

using juggler::fri::Endpoint;
using juggler::fri::FriClient;
using juggler::fri::FriClientParams;
using juggler::fri::FriServer;
using juggler::fri::FriServerParams;
using juggler::fri::Joints;
using juggler::fri::Session;
using juggler::fri::UdpSocket;
using juggler::hal::LatencyHistogram;
using juggler::platform::MonotonicClock;
namespace hal = juggler::hal;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr Joints kHome = {0.0, 1.0472, 0.0, -1.5708, 0.0, -1.0472, 0.0};
constexpr double kLimitDeg[7] = {170, 120, 170, 120, 170, 120, 175};
constexpr double kVelDeg[7] = {98, 98, 100, 130, 140, 180, 180};

void sleep_until_ns(hal::Nanos t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / hal::kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(t_ns % hal::kNanosPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

/// Records the sizes of the FRI datagrams as they pass (robot thread only).
class SizeTap final : public juggler::fri::WireTap {
 public:
  bool outgoing(std::span<const std::uint8_t> d) noexcept override {
    monitor_bytes = d.size();
    monitor_min = std::min(monitor_min, d.size());
    monitor_max = std::max(monitor_max, d.size());
    return true;
  }
  bool incoming(std::span<std::uint8_t> d) noexcept override {
    command_bytes = d.size();
    command_min = std::min(command_min, d.size());
    command_max = std::max(command_max, d.size());
    return true;
  }
  void reset_range() noexcept {
    monitor_min = command_min = SIZE_MAX;
    monitor_max = command_max = 0;
  }
  std::size_t monitor_bytes = 0, command_bytes = 0;
  std::size_t monitor_min = SIZE_MAX, monitor_max = 0, command_min = SIZE_MAX, command_max = 0;
};

/// The samples a histogram holds, as its bin upper edges, ascending (rank r via quantile_ns).
std::vector<hal::Nanos> samples_of(const LatencyHistogram& h) {
  std::vector<hal::Nanos> out;
  const std::uint64_t n = h.count();
  out.reserve(n);
  for (std::uint64_t r = 0; r < n; ++r) {
    // quantile_ns(q) returns the sample of rank floor(q * (n - 1)) + 1; aim at the middle.
    const double q = n > 1 ? (static_cast<double>(r) + 0.5) / static_cast<double>(n - 1) : 0.0;
    out.push_back(h.quantile_ns(std::min(q, 1.0)));
  }
  return out;
}

/// Multiset difference of two ascending sample lists (`all` contains `part`).
std::vector<hal::Nanos> minus(const std::vector<hal::Nanos>& all,
                              const std::vector<hal::Nanos>& part) {
  std::vector<hal::Nanos> out;
  out.reserve(all.size());
  std::set_difference(all.begin(), all.end(), part.begin(), part.end(), std::back_inserter(out));
  return out;
}

struct Summary {
  double p50_us = 0, p90_us = 0, p99_us = 0, max_us = 0;
  std::size_t n = 0;
};
Summary summarize(const std::vector<hal::Nanos>& sorted) {
  Summary s;
  s.n = sorted.size();
  if (s.n == 0) return s;
  // Same rank rule as LatencyHistogram::quantile_ns.
  auto at = [&](double q) {
    const auto i = static_cast<std::size_t>(q * static_cast<double>(s.n - 1));
    return hal::to_micros(sorted[i]);
  };
  s.p50_us = at(0.5);
  s.p90_us = at(0.9);
  s.p99_us = at(0.99);
  s.max_us = hal::to_micros(sorted.back());
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  double duration_s = 20.0;
  std::uint32_t period_ms = 1;
  bool no_pin = false;
  CLI::App cli{"FRI round trip vs plain UDP ping-pong of the same sizes, interleaved, on loopback"};
  cli.add_option("--duration-s", duration_s, "measured time in COMMANDING_ACTIVE (s)")
      ->check(CLI::Range(1.0, 3600.0));
  cli.add_option("--period-ms", period_ms,
                 "FRI send period (ms); the UDP ping runs at the same rate")
      ->check(CLI::Range(1, 100));
  cli.add_flag("--no-pin", no_pin, "leave the threads to the scheduler (no CPU affinity)");
  CLI11_PARSE(cli, argc, argv);

  MonotonicClock clock;
  FriClientParams cp;
  cp.local_address = "127.0.0.1";
  cp.local_port = 0;
  cp.controller_address = "127.0.0.1";
  cp.send_period_s = period_ms * 1e-3;
  cp.connect_timeout_s = 0.0;  // the server starts sending after the client's activate()
  FriServerParams sp;
  sp.local_address = "127.0.0.1";
  sp.local_port = 0;
  sp.client_address = "127.0.0.1";
  sp.send_period_s = cp.send_period_s;
  sp.quality.good_miss = 0.9;
  sp.quality.good_latency = 1.0;
  sp.quality.good_jitter = 1.0;
  sp.quality.fair_miss = 0.95;
  sp.quality.poor_after_silence_s = 1.0;
  sp.answer_timeout_s = 1.0;
  for (std::size_t i = 0; i < 7; ++i) {
    cp.q_min_rad[i] = sp.q_min_rad[i] = -kLimitDeg[i] * kDeg;
    cp.q_max_rad[i] = sp.q_max_rad[i] = kLimitDeg[i] * kDeg;
    cp.qd_max_rad_s[i] = sp.qd_max_rad_s[i] = kVelDeg[i] * kDeg;
    cp.qdd_max_rad_s2[i] = sp.qdd_max_rad_s2[i] = 10.0;
  }
  FriServer server(sp, clock);
  SizeTap tap;
  server.set_wire_tap(&tap);
  server.open(kHome);
  cp.controller_port = server.local_endpoint().port;
  FriClient client(cp, clock);
  client.configure();
  client.activate();
  server.set_client_port(client.local_endpoint().port);

  UdpSocket ping;
  UdpSocket echo;
  ping.open(juggler::fri::make_endpoint("127.0.0.1", 0));
  echo.open(juggler::fri::make_endpoint("127.0.0.1", 0));
  const Endpoint echo_ep = echo.local();

  std::atomic<bool> stop{false};
  std::atomic<std::size_t> echo_bytes{0};  // the reply size (the FRI command message's)

  const hal::Nanos period_ns = juggler::fri::wire_period_ns(period_ms);
  const int n_cpus = static_cast<int>(std::thread::hardware_concurrency());
  auto pin = [n_cpus, no_pin](int cpu) {
    if (n_cpus < 2 || no_pin) return;
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  };
  std::thread client_thread([&] {
    pin(n_cpus - 1);
    while (!stop.load(std::memory_order_relaxed)) {
      hal::ArmState s{};
      if (client.await_state(s, clock.now() + 50'000'000) != hal::Status::kOk) continue;
      (void)client.send(hal::ArmCommand{s.seq, s.q_commanded_rad});
    }
  });
  std::thread echo_thread([&] {
    pin(n_cpus - 1);
    std::array<std::uint8_t, 2048> rx{};
    std::array<std::uint8_t, 2048> tx{};
    while (!stop.load(std::memory_order_relaxed)) {
      if (!echo.wait_readable(50'000'000)) continue;
      std::size_t size = 0;
      Endpoint from{};
      bool truncated = false;
      hal::Nanos age_ns = 0;
      while (echo.receive(rx, size, from, truncated, age_ns) == UdpSocket::Io::kOk) {
        const std::size_t n = std::max<std::size_t>(echo_bytes.load(std::memory_order_relaxed), 4);
        std::memcpy(tx.data(), rx.data(), 4);  // the ping's counter
        (void)echo.send_to(std::span<const std::uint8_t>(tx.data(), n), from);
      }
    }
  });
  pin(0);

  const hal::Nanos half_ns = period_ns / 2;
  const auto measured_periods = static_cast<std::int64_t>(duration_s * 1e3 / period_ms);
  LatencyHistogram udp_hist;
  LatencyHistogram fri_at_entry;
  std::array<std::uint8_t, 2048> ping_tx{};
  std::array<std::uint8_t, 2048> ping_rx{};
  std::size_t ping_bytes = 0;
  std::uint32_t ping_seq = 0;
  hal::Nanos ping_sent_ns = 0;
  bool ping_outstanding = false;
  std::uint64_t udp_lost = 0, udp_late = 0;
  std::uint64_t fri_missing_at_entry = 0, left_at_entry = 0;
  std::int64_t active_from = -1;
  const std::int64_t give_up =
      10'000 / static_cast<std::int64_t>(period_ms);  // 10 s to reach ACTIVE

  hal::Nanos t_ns = clock.now() + period_ns;
  for (std::int64_t k = 0;; ++k, t_ns += period_ns) {
    if (active_from < 0 && k > give_up) {
      std::fprintf(stderr, "fri_rtt_bench: no COMMANDING_ACTIVE within 10 s (session %d)\n",
                   static_cast<int>(server.session()));
      stop = true;
      client_thread.join();
      echo_thread.join();
      return 1;
    }
    if (active_from >= 0 && k - active_from >= measured_periods) break;
    sleep_until_ns(t_ns);
    server.poll_answers();
    juggler::fri::RobotSnapshot snap;
    snap.q = server.commanded_position();
    snap.stamp_ns = clock.now();
    (void)server.send_monitor(snap);

    if (active_from < 0) {
      if (server.session() != Session::kCommandingActive || tap.command_bytes == 0) continue;
      // From here on: the same datagram sizes for the UDP pair, both columns counted.
      active_from = k;
      fri_at_entry = server.answer_latency();
      fri_missing_at_entry = server.counters().missing;
      left_at_entry = server.counters().commanding_left;
      ping_bytes = std::max<std::size_t>(tap.monitor_bytes, 4);
      echo_bytes = tap.command_bytes;
      tap.reset_range();
    }

    sleep_until_ns(t_ns + half_ns);
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = false;
    hal::Nanos age_ns = 0;
    while (ping.receive(ping_rx, size, from, truncated, age_ns) == UdpSocket::Io::kOk) {
      std::uint32_t seq = 0;
      std::memcpy(&seq, ping_rx.data(), 4);
      if (from == echo_ep && ping_outstanding && seq == ping_seq) {
        udp_hist.add(clock.now() - age_ns - ping_sent_ns);
        ping_outstanding = false;
      } else {
        ++udp_late;
      }
    }
    if (ping_outstanding) ++udp_lost;
    if (k - active_from >= measured_periods - 1) continue;  // the last period: nothing new out
    ++ping_seq;
    std::memcpy(ping_tx.data(), &ping_seq, 4);
    ping_sent_ns = clock.now();
    ping_outstanding = ping.send_to(std::span<const std::uint8_t>(ping_tx.data(), ping_bytes),
                                    echo_ep) == UdpSocket::Io::kOk;
  }
  server.poll_answers();
  stop = true;
  client_thread.join();
  echo_thread.join();

  const auto fri = summarize(minus(samples_of(server.answer_latency()), samples_of(fri_at_entry)));
  const auto udp = summarize(samples_of(udp_hist));
  const auto& sc = server.counters();
  const auto& cc = client.counters();
  std::printf(
      "FRI round trip vs plain UDP ping-pong on loopback, interleaved every %.1f ms, %u ms "
      "period, %.0f s, %s\n",
      period_ms * 0.5, period_ms, duration_s,
      no_pin || n_cpus < 2 ? "threads not pinned"
                           : "client and echo on the last CPU, robot on CPU 0");
  std::printf(
      "datagrams: monitoring %zu-%zu B (robot -> client), command %zu-%zu B (client -> robot); "
      "UDP ping %zu B, echo %zu B\n",
      tap.monitor_min, tap.monitor_max, tap.command_min, tap.command_max, ping_bytes,
      echo_bytes.load());
  const auto fri_beyond = static_cast<unsigned long long>(sc.missing - fri_missing_at_entry);
  std::printf("%-26s %9s %9s %9s %9s %9s %12s\n", "", "p50 (us)", "p90 (us)", "p99 (us)",
              "max (us)", "samples", "> 1 period");
  std::printf("%-26s %9.0f %9.0f %9.0f %9.0f %9zu %12llu\n", "UDP ping-pong", udp.p50_us,
              udp.p90_us, udp.p99_us, udp.max_us, udp.n, static_cast<unsigned long long>(udp_lost));
  std::printf("%-26s %9.0f %9.0f %9.0f %9.0f %9zu %12llu\n", "FRI server <-> client", fri.p50_us,
              fri.p90_us, fri.p99_us, fri.max_us, fri.n, fri_beyond);
  std::printf("%-26s %9.2f %9s %9.2f\n", "ratio FRI / UDP", fri.p50_us / udp.p50_us, "",
              fri.p99_us / udp.p99_us);
  std::printf("client receive-to-send (whole run): p50 %.0f us, p99 %.0f us, max %.0f us\n",
              hal::to_micros(client.round_trip().median_ns()),
              hal::to_micros(client.round_trip().p99_ns()),
              hal::to_micros(client.round_trip().max_ns()));
  std::printf(
      "FRI answers after the next message %llu, commanding left %llu; UDP echoes after the "
      "next ping %llu\n",
      static_cast<unsigned long long>(sc.late),
      static_cast<unsigned long long>(sc.commanding_left - left_at_entry),
      static_cast<unsigned long long>(udp_late));
  std::printf("client: delivered %llu, answers %llu, stale %llu, rejected %llu\n",
              static_cast<unsigned long long>(cc.delivered),
              static_cast<unsigned long long>(cc.answers),
              static_cast<unsigned long long>(cc.stale),
              static_cast<unsigned long long>(cc.rejected.total()));
  return fri.n > 0 && udp.n > 0 ? 0 : 1;
}
