#pragma once
// The checks every ball sample from DDS passes before it reaches the estimator, and the mapping of
// the tracker's capture stamps onto the HAL clock. Pure value types and pure functions: no DDS, no
// heap, no clock reads, so a fuzzer can drive them with arbitrary input
// (tests/fuzz/dds_sample_fuzz).
//
// All functions here are `noexcept`, never allocate or block and may be called from any thread
// (they touch only their arguments).
#include <array>
#include <cstddef>
#include <cstdint>

#include "juggler/hal/latency_histogram.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::dds {

using hal::Nanos;

/// One sample as it came off the wire (the IDL type's fields, in plain C++).
struct RawBallSample {
  std::uint32_t tracker_id;
  Nanos capture_ns;  ///< on the tracker's clock
  std::uint32_t seq;
  double position_m[3];  ///< robot base frame
  float sigma_m;
};

/// The tracker ids a reader accepts (`dds.tracker_ids`): a fixed list, no heap. A sample from
/// any other id is rejected before it touches a track (`Verdict::kForeignTracker`).
struct TrackerIds {
  /// At most this many ids, one track slot each.
  static constexpr std::size_t kMax = 8;
  std::array<std::uint32_t, kMax> ids{1};
  std::size_t count = 1;  ///< ids[0..count) are accepted; 0 accepts none

  /// Position of `id` in the list, or -1 if it is not one of them.
  [[nodiscard]] constexpr int index_of(std::uint32_t id) const noexcept {
    for (std::size_t i = 0; i < count && i < kMax; ++i) {
      if (ids[i] == id) return static_cast<int>(i);
    }
    return -1;
  }
  [[nodiscard]] constexpr bool contains(std::uint32_t id) const noexcept {
    return index_of(id) >= 0;
  }
};

/// What the check decided. Every value has its own counter in `SampleCounters`.
enum class Verdict : std::uint8_t {
  kAccepted,        ///< passed every check
  kRestart,         ///< passed; the tracker started over (sequence jumped back): track reset
  kClockSync,       ///< good, but held back: the track's clock estimate is still locking
  kClockStep,       ///< good, but held back: the clock estimate fell so far that this sample
                    ///< would map to or before the last one passed on (stamps stay increasing)
  kNonFinite,       ///< NaN or infinity in the position or sigma
  kImplausible,     ///< outside the workspace box, sigma <= 0 or above the limit
  kStale,           ///< older than `max_age_ns` when received (on the HAL clock)
  kFuture,          ///< mapped capture time later than its receive time by more than the tolerance
  kDuplicate,       ///< same sequence number as the newest accepted one of this tracker
  kOutOfOrder,      ///< older sequence number than the newest accepted one (a small step back)
  kStampBackwards,  ///< newer sequence number but an earlier capture stamp than the last one
  kForeignTracker,  ///< a tracker id not among the configured `tracker_ids`: not read at all
  kCount,
};
[[nodiscard]] const char* to_string(Verdict v) noexcept;
[[nodiscard]] constexpr bool accepted(Verdict v) noexcept {
  return v == Verdict::kAccepted || v == Verdict::kRestart;
}
/// True for verdicts that update the track (accepted ones and clock-sync ones).
[[nodiscard]] constexpr bool updates_track(Verdict v) noexcept {
  return accepted(v) || v == Verdict::kClockSync || v == Verdict::kClockStep;
}

/// How the tracker's capture stamps relate to the HAL clock.
enum class TrackerClock : std::uint8_t {
  kSameAsHal,  ///< the tracker stamps with the HAL clock itself (CLOCK_MONOTONIC on this machine)
  kEstimate,   ///< another clock: estimate offset and drift from capture stamps and receive times
};

struct SampleCheckParams {
  TrackerIds tracker_ids;                 ///< the trackers accepted (default: id 1 alone)
  Nanos max_age_ns = 100'000'000;         ///< reject samples older than this when received (100 ms)
  Nanos future_tolerance_ns = 5'000'000;  ///< accept capture up to this far after receipt (5 ms)
  double max_abs_position_m = 5.0;        ///< workspace box: |x|, |y|, |z| at most this (m)
  double max_sigma_m = 0.5;               ///< a sigma above this is not a measurement (m)
  /// A step back in sequence of at least this many is a tracker restart, not a reordering.
  std::uint32_t restart_min_jump = 64;
  /// A step back in sequence after this long without an accepted sample is a restart (ns).
  Nanos restart_gap_ns = 500'000'000;
  TrackerClock clock = TrackerClock::kEstimate;
  /// How fast the offset estimate may rise (ppm of elapsed time): the largest drift followed.
  double max_drift_ppm = 200.0;
  /// kEstimate only: a new (or restarted) track's samples only train the clock estimate until
  /// samples have arrived at this many distinct receive times. The first sample alone fixes the
  /// offset at its own latency and every faster one after it lowers the offset; until it settles,
  /// samples taken in one poll would map to the same HAL time. 0 passes every sample at once.
  std::uint32_t clock_sync_samples = 8;
};

/// Maps a tracker's stamps onto the HAL clock: hal = capture + offset.
///
/// The offset is the running minimum of (receive time - capture stamp): the sample that travelled
/// fastest bounds the offset from above, so a new minimum is taken at once; the estimate may rise
/// only at `max_drift_ppm` of elapsed time, which follows a tracker clock that runs slow without
/// letting one delayed sample pull the stamps late. The mapped stamp is therefore late by the
/// smallest one-way latency seen (tens of microseconds on loopback); one clock cannot tell offset
/// from minimum latency. `drift_ppm()` reports the mean drift since the first sample.
struct ClockMapper {
  bool locked = false;
  Nanos offset_ns = 0;        ///< current estimate: hal = capture + offset_ns
  Nanos first_offset_ns = 0;  ///< offset at lock, for the drift estimate
  Nanos first_receive_ns = 0;
  Nanos last_receive_ns = 0;

  /// Feeds one (capture stamp, receive time) pair.
  void observe(Nanos capture_ns, Nanos receive_ns, double max_drift_ppm) noexcept;
  /// capture + offset, saturated (stamps from the wire may be anything).
  [[nodiscard]] Nanos to_hal(Nanos capture_ns) const noexcept;
  /// Mean drift of the offset since lock (ppm; positive: the tracker clock runs slow), 0 before 1
  /// s.
  [[nodiscard]] double drift_ppm() const noexcept;
};

/// What the checker remembers of one tracker id.
struct TrackState {
  bool active = false;
  std::uint32_t tracker_id = 0;
  std::uint32_t last_seq = 0;        ///< newest accepted sequence number
  Nanos last_capture_ns = 0;         ///< its capture stamp (tracker clock)
  Nanos last_accept_receive_ns = 0;  ///< HAL time it was received (accepted or clock sync)
  std::uint32_t sync_left = 0;       ///< samples still to hold back while the clock locks
  bool passed_any = false;           ///< a sample of this track was passed on since (re)start
  Nanos last_passed_hal_ns = 0;      ///< mapped stamp of the last one passed on
  ClockMapper clock;
};

struct CheckResult {
  Verdict verdict;
  TrackState next;           ///< the track after this sample (unchanged when rejected)
  hal::BallObservation obs;  ///< the sample on the HAL clock; meaningful when accepted
  Nanos age_ns;              ///< receive time minus mapped capture time (0 when not computed)
  bool restart;              ///< this sample showed the tracker restarted (track reset)
};

/// The check, pure: given a track's state (inactive for a tracker never seen), one sample and the
/// HAL time it was received, says whether to pass it on and what the track becomes.
/// Rules, in order: a configured tracker id -> finite -> plausible -> sequence (duplicate, out of
/// order, restart, stamp going backwards) -> clock mapping -> stale / future -> held back while the
/// clock locks (kEstimate)
/// -> held back if its mapped stamp is not after the last one passed on (kEstimate): passed
/// samples of a track have strictly increasing HAL stamps.
/// A restart on a sample held back for clock sync sets `restart` with verdict kClockSync; a
/// rejected sample never sets it (the track stays as it was).
[[nodiscard]] CheckResult check_sample(const TrackState& track, const RawBallSample& sample,
                                       Nanos receive_ns, const SampleCheckParams& params) noexcept;

/// Counts per verdict, plus diagnostics of the last accepted sample.
struct SampleCounters {
  std::array<std::uint64_t, static_cast<std::size_t>(Verdict::kCount)> by_verdict{};
  std::uint64_t invalid = 0;      ///< DDS samples without data (dispose / unregister notices)
  std::uint64_t new_tracks = 0;   ///< tracker ids seen for the first time (their first sample)
  std::uint64_t restarts = 0;     ///< tracker restarts detected (passed on or held for clock sync)
  Nanos last_raw_capture_ns = 0;  ///< raw tracker stamp of the newest accepted sample
  Nanos last_receive_ns = 0;      ///< its receive time (HAL clock)
  Nanos last_age_ns = 0;          ///< its age at receipt (HAL clock)
  hal::LatencyHistogram age;      ///< age at receipt of every accepted sample (HAL clock)
  [[nodiscard]] std::uint64_t count(Verdict v) const noexcept {
    return by_verdict[static_cast<std::size_t>(v)];
  }
  /// Samples dropped as bad data (every verdict but accepted, restart, clock sync and step).
  [[nodiscard]] std::uint64_t rejected() const noexcept;
};

/// The counts the run summary reports (`dds_ball_*`): one per verdict, named as `to_string` names
/// it, as `f(name, count)`. Not for the loop.
template <class F>
void for_each_field(const SampleCounters& c, F&& f) {
  for (std::size_t v = 0; v < static_cast<std::size_t>(Verdict::kCount); ++v) {
    f(to_string(static_cast<Verdict>(v)), c.by_verdict[v]);
  }
}

/// The stateful wrapper: a fixed table of tracks (no heap), one slot per configured tracker id.
class SampleFilter {
 public:
  static constexpr std::size_t kMaxTrackers = TrackerIds::kMax;
  explicit SampleFilter(const SampleCheckParams& params = {}) noexcept : params_(params) {}

  /// Checks one sample, updates its track and the counters; writes `out` when accepted.
  [[nodiscard]] Verdict process(const RawBallSample& sample, Nanos receive_ns,
                                hal::BallObservation& out) noexcept;
  [[nodiscard]] const SampleCounters& counters() const noexcept { return counters_; }
  /// The track of `tracker_id`, or nullptr if never seen (or not a configured id).
  [[nodiscard]] const TrackState* track(std::uint32_t tracker_id) const noexcept;
  [[nodiscard]] const SampleCheckParams& params() const noexcept { return params_; }
  /// Counts a DDS sample that carried no data (an instance disposed or unregistered).
  void note_invalid() noexcept { ++counters_.invalid; }

 private:
  SampleCheckParams params_;
  std::array<TrackState, kMaxTrackers> tracks_{};
  SampleCounters counters_{};
};

}  // namespace juggler::dds
