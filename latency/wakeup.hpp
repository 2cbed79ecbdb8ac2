#pragma once
// juggler-latency's measurement: the loop's wake-up path as the hil and lab deployments run it.
//
// A sender thread plays the robot controller: paced like juggler-emulator (absolute
// CLOCK_MONOTONIC deadlines, missed ones skipped and counted), it sends a real FRI monitoring
// message (FriServer, the emulator's robot side) every period on loopback, and takes the answers.
// The loop, on the calling thread with the juggler's real-time set-up (LoopRealtime), blocks in
// FriClient::await_state on the FRI socket as the juggler's executive does (deadline two periods
// ahead), answers each state (the interpolator's position, a hold) and records, for each state,
// the time from the datagram's kernel receive stamp (SO_TIMESTAMPNS, FriClient::last_receive_ns)
// to await_state's return, into storage sized before the loop starts. Start-up and shutdown
// allocate; the loop does not.
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"
#include "juggler/hal/latency_histogram.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::latency {

/// What the loop blocks on. kFri is the juggler's path; the other two take it apart: kUdp the
/// same datagrams read from a bare socket (ppoll, recvmsg: the kernel's socket wake-up alone,
/// without the FRI client's drain, decode and rules), kTimer no datagram at all but an absolute
/// clock_nanosleep each period (cyclictest's own measurement, latency from the deadline).
enum class WakePath : std::uint8_t { kFri, kUdp, kTimer };

struct WakeupOptions {
  WakePath path = WakePath::kFri;
  hal::Nanos period_ns = 1'000'000;  ///< the FRI send period (whole milliseconds, 1-100 ms)
  double seconds = 10.0;             ///< measured time: seconds / period states
  cfg::RealtimeSettings loop;        ///< the loop thread's set-up (its cpu: -1 unpinned)
  cfg::RealtimeSettings sender;  ///< the sender thread's (lock_memory off: the loop's covers it)
  int warmup_states = 10;        ///< states delivered before the window opens (not counted)
};

struct WakeupResult {
  std::uint64_t expected = 0;  ///< states the window holds: seconds / period
  /// Wake-up latencies (ns), one per wake-up of the loop in the window, in order: from the kernel
  /// receive stamp of the state delivered to await_state's return; when newer states had
  /// arrived before the loop read it (superseded), from the sender's clock right before the
  /// sendto of the oldest of them (the one the loop should have woken for). Timer path: from the
  /// deadline slept to.
  std::vector<std::int64_t> latency_ns;
  /// Index into the window (sequence counter minus the first) of each sample.
  std::vector<std::uint32_t> index;
  /// Wake-ups for a single datagram (none superseded) more than a period after it arrived.
  std::uint64_t above_period = 0;
  std::uint64_t superseded = 0;  ///< datagrams superseded by a newer one before the loop read them
  /// Datagrams (deadlines) of the window with no sample: not there when the run ended (timer
  /// path: deadlines skipped because the loop woke a period late or more).
  std::uint64_t never_delivered = 0;
  std::uint64_t timeouts = 0;  ///< await_state returned without a state (two periods)
  std::uint64_t stale = 0;     ///< FriClient's count of superseded states (warm-up included)
  /// Kernel stamps too old for the client (above 4 periods): those states are timed from the send.
  std::uint64_t discarded_stamps = 0;
  bool loop_fifo = false;  ///< the loop ran SCHED_FIFO
  bool sender_fifo = false;
  std::vector<std::string> warnings;  ///< the sender's real-time warnings (the loop's are printed)
  hal::LatencyHistogram sender_late;  ///< how late the sender woke for each period
  std::uint64_t sender_periods = 0;
  /// Periods the sender did not send in: it woke more than half a period late, so it skips the
  /// period instead of sending two datagrams closer than half a period (a burst the loop would
  /// read as one, its fault only for the sender's lateness).
  std::uint64_t sender_skipped = 0;
  std::size_t datagram_bytes = 0;  ///< size of the monitoring datagrams sent

  /// Datagrams (deadlines) of the window the loop did not serve in time: delivered more than a
  /// period after they arrived, superseded by a newer one before the loop read them (the sender
  /// keeps its datagrams at least half a period apart, so the loop was at least that late: a
  /// period the juggler would not have answered), or never seen.
  [[nodiscard]] std::uint64_t overruns() const noexcept {
    return above_period + superseded + never_delivered;
  }
};

/// The measurement's window: `r.expected` consecutive datagrams (or deadlines) after a warm-up,
/// one sample per wake-up of the loop written into `r.latency_ns` and `r.index`, which the caller
/// sizes to `r.expected` before the loop (the loop allocates nothing). Loop thread.
class WakeupWindow {
 public:
  /// `warmup`: wake-ups before the window opens (the one after the last opens it).
  WakeupWindow(WakeupResult& r, hal::Nanos period_ns, int warmup) noexcept;
  /// One wake-up: it served datagram `newest` (numbers count datagrams, the sequence counter, or
  /// deadlines); `oldest` is the first one it should have woken for, from whose arrival
  /// `latency_ns` runs, and those from `oldest` up to before `newest` were superseded (counted,
  /// no sample). A sample above one period that superseded nothing counts in `above_period`.
  /// Returns false once the window is complete (its last datagram served or passed).
  bool add(std::uint32_t oldest, std::uint32_t newest, hal::Nanos latency_ns) noexcept;
  /// After the loop: the storage cut to the samples taken, the datagrams neither sampled nor
  /// superseded counted as never delivered.
  void finish();

 private:
  WakeupResult& r_;
  hal::Nanos period_ns_;
  int warmup_;
  std::uint32_t first_ = 0;
  std::size_t filled_ = 0;
};

/// Runs the measurement on the calling thread (the loop) and a sender thread. Throws
/// std::runtime_error (one line) when a socket cannot be opened or, in mode enforce, a real-time
/// setting cannot be applied.
[[nodiscard]] WakeupResult measure_wakeup(const WakeupOptions& options);

/// The figures of a set of samples (ns), rank rule floor(q * (n - 1)) as hal::LatencyHistogram.
struct LatencyFigures {
  std::uint64_t samples = 0;
  double min_us = 0, median_us = 0, p99_us = 0, p999_us = 0, max_us = 0, mean_us = 0;
};
[[nodiscard]] LatencyFigures figures_of(std::vector<std::int64_t> latency_ns);

/// The histogram in cyclictest's `-h US` shape: one line `%06d %06lu` per microsecond bucket
/// 0..US-1 (a latency of k.x us in bucket k, as cyclictest truncates), then `# Total:`, `# Min
/// Latencies:`, `# Avg Latencies:`, `# Max Latencies:`, `# Histogram Overflows:` and the window
/// indices of the first overflows, so one parser reads both programs' histograms.
[[nodiscard]] std::string cyclictest_histogram(const WakeupResult& result, int buckets_us);

}  // namespace juggler::latency
