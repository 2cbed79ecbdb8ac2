#include "wakeup.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <exception>
#include <numeric>
#include <span>
#include <stdexcept>
#include <stop_token>
#include <thread>

#include "emulator/rt_pacer.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/platform/monotonic_clock.hpp"
#include "juggler/platform/realtime.hpp"

namespace juggler::latency {
namespace {

// The robot stands at the paper's start pose and is commanded to hold it; the limits only have
// to admit that (both ends check them).
constexpr fri::Joints kHome = {0.0, 1.0472, 0.0, -1.5708, 0.0, -1.0472, 0.0};
constexpr double kPositionLimit_rad = 2.9;
constexpr double kVelocityLimit_rad_s = 1.5;
constexpr double kAccelerationLimit_rad_s2 = 10.0;
constexpr hal::Nanos kWarmupNs = 250'000'000;

template <class Params>
void set_limits(Params& p) {
  for (std::size_t j = 0; j < fri::kMaxJoints; ++j) {
    p.q_min_rad[j] = -kPositionLimit_rad;
    p.q_max_rad[j] = kPositionLimit_rad;
    p.qd_max_rad_s[j] = kVelocityLimit_rad_s;
    p.qdd_max_rad_s2[j] = kAccelerationLimit_rad_s2;
  }
}

/// When each monitoring datagram left, by sequence counter (FriServer numbers them from 0 in
/// the order sent), for the loop to time a state superseded before it was read: written by the
/// sender right before its sendto, read by the loop a few periods later. A ring: older entries
/// are overwritten.
class SendTimes {
 public:
  static constexpr std::uint32_t kSize = 4096;
  void store(std::uint32_t seq, hal::Nanos t_ns) noexcept {
    ns_[seq % kSize].store(t_ns, std::memory_order_release);
  }
  [[nodiscard]] hal::Nanos load(std::uint32_t seq) const noexcept {
    return ns_[seq % kSize].load(std::memory_order_acquire);
  }

 private:
  std::array<std::atomic<hal::Nanos>, kSize> ns_{};
};

/// Notes the size and send time of the monitoring datagrams as they leave (sender thread only).
class SendTap final : public fri::WireTap {
 public:
  explicit SendTap(SendTimes& times) : times_(times) {}
  bool outgoing(std::span<const std::uint8_t> d) noexcept override {
    times_.store(seq_++, clock_.now());
    bytes = d.size();
    return true;
  }
  bool incoming(std::span<std::uint8_t>) noexcept override { return true; }
  std::size_t bytes = 0;

 private:
  SendTimes& times_;
  platform::MonotonicClock clock_;
  std::uint32_t seq_ = 0;
};

/// What the sender thread hands back after it is joined.
struct SenderOutcome {
  std::atomic<int> state{0};  // 0 starting, 1 sending, 2 failed
  std::string error;
  bool fifo = false;
  std::vector<std::string> warnings;
  hal::LatencyHistogram late;
  std::uint64_t periods = 0, skipped = 0;
  std::size_t bytes = 0;
};

// The robot controller: a monitoring message every period, paced like juggler-emulator, except
// that a period it wakes more than half a period late for is skipped (never two datagrams closer
// than half a period).
void send_monitoring(std::stop_token stop, fri::FriServer& server, const WakeupOptions& o,
                     SendTimes& times, SenderOutcome& out) {
  try {
    const platform::RealtimeScope realtime(o.sender);
    out.fifo = realtime.fifo();
    out.warnings = realtime.warnings();
    SendTap tap(times);
    server.set_wire_tap(&tap);
    const platform::MonotonicClock clock;
    emu::RealTimePacer pacer(o.period_ns);
    fri::RobotSnapshot snapshot;
    snapshot.q = kHome;
    (void)pacer.start();
    out.state.store(1);
    while (!stop.stop_requested()) {
      const hal::Nanos deadline = pacer.wait();
      const hal::Nanos late_ns = clock.now() - deadline;
      out.late.add(late_ns);
      (void)server.poll_answers();
      if (2 * late_ns > o.period_ns) {
        ++out.skipped;
        continue;
      }
      snapshot.stamp_ns = deadline;
      (void)server.send_monitor(snapshot);
    }
    out.periods = pacer.stats().periods;
    out.skipped += pacer.stats().missed;
    out.bytes = tap.bytes;
    server.set_wire_tap(nullptr);
  } catch (const std::exception& e) {
    out.error = e.what();
    out.state.store(2);
  }
}

// The juggler's path: FriClient::await_state with the executive's deadline (two periods), each
// state answered (the interpolator's position: a hold). The latency is the clock at return minus
// the kernel receive time of the state delivered; when the client superseded states (newer ones
// had arrived before the loop read them), it runs from the send of the oldest of them instead:
// the loop should have woken for that one (cyclictest likewise times a late wake-up from the
// deadline it slept to and skips the ones that passed meanwhile).
void loop_fri(fri::FriClient& client, WakeupWindow& window, WakeupResult& r, hal::Nanos period_ns,
              hal::Nanos give_up_ns, const SenderOutcome& sender, const SendTimes& sent) {
  const platform::MonotonicClock clock;
  hal::ArmState state{};
  bool have_prev = false;
  std::uint32_t prev_seq = 0;
  std::uint64_t discarded_before = client.discarded_stamps();
  for (;;) {
    const hal::Status arrived = client.await_state(state, clock.now() + 2 * period_ns);
    const hal::Nanos returned_ns = clock.now();
    if (arrived == hal::Status::kOk) {
      const std::uint32_t gap = have_prev ? state.seq - prev_seq : 1;
      const std::uint32_t oldest = gap > 1 && gap < SendTimes::kSize / 2 ? prev_seq + 1 : state.seq;
      // A stamp older than FriClient::kMaxStampAgePeriods is discarded (the client takes the
      // datagram as received when read): such a state is timed from its send as well.
      const std::uint64_t discarded = client.discarded_stamps();
      const hal::Nanos arrival_ns = oldest != state.seq || discarded != discarded_before
                                        ? sent.load(oldest)
                                        : client.last_receive_ns();
      discarded_before = discarded;
      (void)client.send(hal::ArmCommand{state.seq, state.q_commanded_rad});
      have_prev = true;
      prev_seq = state.seq;
      if (!window.add(oldest, state.seq, returned_ns - arrival_ns)) return;
    } else if (arrived == hal::Status::kError) {
      throw std::runtime_error("fri: await_state failed");
    } else {
      ++r.timeouts;
    }
    if (returned_ns > give_up_ns || sender.state.load() == 2) return;
  }
}

// The bare socket: ppoll, then recvmsg of every datagram waiting (counted, not decoded); the
// latency runs from the kernel stamp of the first, the others were superseded.
void loop_udp(fri::UdpSocket& socket, WakeupWindow& window, WakeupResult& r, hal::Nanos period_ns,
              hal::Nanos give_up_ns, const SenderOutcome& sender) {
  const platform::MonotonicClock clock;
  std::array<std::uint8_t, fri::kMaxDatagramBytes + 1> buf{};
  std::uint32_t received = 0;
  for (;;) {
    if (socket.wait_readable(2 * period_ns)) {
      const std::uint32_t oldest = received;
      hal::Nanos arrival_ns = 0;
      for (;;) {
        std::size_t size = 0;
        fri::Endpoint from{};
        bool truncated = false;
        hal::Nanos age_ns = 0;
        const auto io = socket.receive(buf, size, from, truncated, age_ns);
        if (io == fri::UdpSocket::Io::kWouldBlock) break;
        if (io == fri::UdpSocket::Io::kError) throw std::runtime_error("udp: receive failed");
        if (received++ == oldest) arrival_ns = clock.now() - age_ns;
      }
      if (received != oldest && !window.add(oldest, received - 1, clock.now() - arrival_ns)) {
        return;
      }
    } else {
      ++r.timeouts;
    }
    if (clock.now() > give_up_ns || sender.state.load() == 2) return;
  }
}

// cyclictest's measurement: an absolute clock_nanosleep to each deadline, the latency from it;
// deadlines that passed while the loop was late are skipped (never seen), as cyclictest does.
void loop_timer(WakeupWindow& window, hal::Nanos period_ns) {
  const platform::MonotonicClock clock;
  emu::RealTimePacer pacer(period_ns);
  (void)pacer.start();
  for (;;) {
    const hal::Nanos deadline = pacer.wait();
    const hal::Nanos latency_ns = clock.now() - deadline;
    const auto number = static_cast<std::uint32_t>((deadline - pacer.start_ns()) / period_ns);
    if (!window.add(number, number, latency_ns)) return;
  }
}

/// The warm-up for the options: as given, or a quarter of a second's worth (at least 10).
int warmup_of(const WakeupOptions& o) {
  return o.warmup_states >= 0 ? o.warmup_states
                              : std::max(10, static_cast<int>(kWarmupNs / o.period_ns));
}

}  // namespace

WakeupWindow::WakeupWindow(WakeupResult& r, hal::Nanos period_ns, int warmup) noexcept
    : r_(r), period_ns_(period_ns), warmup_(warmup) {}

bool WakeupWindow::add(std::uint32_t oldest, std::uint32_t newest, hal::Nanos latency_ns) noexcept {
  if (warmup_ > 0) {
    if (--warmup_ == 0) first_ = newest + 1;
    return true;
  }
  const std::uint32_t k = oldest - first_;
  if (k >= r_.expected || filled_ >= r_.latency_ns.size()) return false;
  r_.latency_ns[filled_] = latency_ns;
  r_.index[filled_] = k;
  ++filled_;
  const auto last =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(newest - first_, r_.expected - 1));
  r_.superseded += last - k;
  if (last == k && latency_ns > period_ns_) ++r_.above_period;
  return last + 1 < r_.expected;
}

void WakeupWindow::finish() {
  r_.latency_ns.resize(filled_);
  r_.index.resize(filled_);
  r_.never_delivered = r_.expected - filled_ - r_.superseded;
}

WakeupResult measure_wakeup(const WakeupOptions& o) {
  WakeupResult r;
  const double periods = o.seconds * 1e9 / static_cast<double>(o.period_ns);
  r.expected = static_cast<std::uint64_t>(std::max(1.0, std::floor(periods + 0.5)));
  r.latency_ns.resize(r.expected);  // the fixed storage the loop fills
  r.index.resize(r.expected);
  WakeupWindow window(r, o.period_ns, warmup_of(o));

  const platform::MonotonicClock clock;
  fri::FriServerParams sp;
  sp.local_address = sp.client_address = "127.0.0.1";
  sp.local_port = 0;
  sp.send_period_s = hal::to_seconds(o.period_ns);
  set_limits(sp);
  fri::FriServer server(sp, clock);
  server.open(kHome);

  fri::FriClientParams cp;
  cp.local_address = cp.controller_address = "127.0.0.1";
  cp.local_port = 0;
  cp.controller_port = server.local_endpoint().port;
  cp.send_period_s = sp.send_period_s;
  cp.connect_timeout_s = 0.0;  // the loop below waits for the sender itself
  set_limits(cp);
  fri::FriClient client(cp, clock);
  fri::UdpSocket socket;
  if (o.path == WakePath::kFri) {
    client.configure();
    server.set_client_port(client.local_endpoint().port);
  } else if (o.path == WakePath::kUdp) {
    socket.open(fri::make_endpoint("127.0.0.1", 0));
    server.set_client_port(socket.local().port);
  }

  SenderOutcome sender;
  SendTimes send_times;
  {
    std::jthread sender_thread;
    if (o.path != WakePath::kTimer) {
      sender_thread = std::jthread(send_monitoring, std::ref(server), std::cref(o),
                                   std::ref(send_times), std::ref(sender));
      while (sender.state.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (sender.state.load() == 2) {
        sender_thread.join();
        throw std::runtime_error("sender: " + sender.error);
      }
    }
    // The sender exists before the loop's set-up, so it keeps its own (LoopRealtime's
    // promote_helper_threads is for the juggler's helpers, below the loop; not called here).
    const platform::LoopRealtime realtime(o.loop, "juggler-latency");
    r.loop_fifo = realtime.fifo();
    // The window counts datagrams, and the sender skips a period it wakes late for: time enough
    // for a loaded machine's skips, then the datagrams missing count as never seen.
    const hal::Nanos give_up_ns = clock.now() + hal::to_nanos(1.5 * o.seconds) + kWarmupNs +
                                  10 * o.period_ns + hal::to_nanos(1.0);
    switch (o.path) {
      case WakePath::kFri:
        client.activate();
        loop_fri(client, window, r, o.period_ns, give_up_ns, sender, send_times);
        break;
      case WakePath::kUdp: loop_udp(socket, window, r, o.period_ns, give_up_ns, sender); break;
      case WakePath::kTimer: loop_timer(window, o.period_ns); break;
    }
    if (sender_thread.joinable()) sender_thread.request_stop();
  }
  if (sender.state.load() == 2) throw std::runtime_error("sender: " + sender.error);
  window.finish();
  r.stale = client.counters().stale;
  r.discarded_stamps = client.discarded_stamps() + socket.discarded_stamps();
  r.sender_fifo = sender.fifo;
  r.warnings = sender.warnings;
  r.sender_late = sender.late;
  r.sender_periods = sender.periods;
  r.sender_skipped = sender.skipped;
  r.datagram_bytes = sender.bytes;
  server.close();
  return r;
}

LatencyFigures figures_of(std::vector<std::int64_t> ns) {
  LatencyFigures f;
  f.samples = ns.size();
  if (ns.empty()) return f;
  std::sort(ns.begin(), ns.end());
  const auto at = [&](double q) {
    return hal::to_micros(ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]);
  };
  f.min_us = hal::to_micros(ns.front());
  f.median_us = at(0.5);
  f.p99_us = at(0.99);
  f.p999_us = at(0.999);
  f.max_us = hal::to_micros(ns.back());
  f.mean_us = hal::to_micros(std::accumulate(ns.begin(), ns.end(), std::int64_t{0})) /
              static_cast<double>(ns.size());
  return f;
}

std::string cyclictest_histogram(const WakeupResult& r, int buckets_us) {
  std::vector<std::uint64_t> bins(static_cast<std::size_t>(std::max(buckets_us, 1)), 0);
  std::vector<std::uint32_t> overflow_at;
  std::uint64_t total = 0, overflows = 0;
  std::int64_t min_us = 0, max_us = 0, sum_us = 0;
  for (std::size_t i = 0; i < r.latency_ns.size(); ++i) {
    const std::int64_t us = std::max<std::int64_t>(r.latency_ns[i], 0) / 1000;  // truncated
    min_us = i == 0 ? us : std::min(min_us, us);
    max_us = std::max(max_us, us);
    sum_us += us;
    if (us < static_cast<std::int64_t>(bins.size())) {
      ++bins[static_cast<std::size_t>(us)];
      ++total;
    } else {
      ++overflows;
      overflow_at.push_back(r.index[i]);
    }
  }
  const std::int64_t avg_us =
      r.latency_ns.empty() ? 0 : sum_us / static_cast<std::int64_t>(r.latency_ns.size());
  std::string out = "# Histogram\n";
  char line[160];
  for (std::size_t b = 0; b < bins.size(); ++b) {
    std::snprintf(line, sizeof line, "%06zu %06" PRIu64 "\n", b, bins[b]);
    out += line;
  }
  std::snprintf(line, sizeof line, "# Total: %09" PRIu64 "\n", total);
  out += line;
  std::snprintf(line, sizeof line,
                "# Min Latencies: %05" PRId64 "\n# Avg Latencies: %05" PRId64
                "\n# Max Latencies: %05" PRId64 "\n",
                min_us, avg_us, max_us);
  out += line;
  std::snprintf(line, sizeof line, "# Histogram Overflows: %05" PRIu64 "\n", overflows);
  out += line;
  out += "# Histogram Overflow at cycle number:\n# Thread 0:";
  constexpr std::size_t kListed = 10;
  for (std::size_t i = 0; i < std::min(kListed, overflow_at.size()); ++i) {
    std::snprintf(line, sizeof line, " %05" PRIu32, overflow_at[i]);
    out += line;
  }
  if (overflow_at.size() > kListed) {
    std::snprintf(line, sizeof line, " # %05zu others", overflow_at.size() - kListed);
    out += line;
  }
  out += "\n";
  return out;
}

}  // namespace juggler::latency
