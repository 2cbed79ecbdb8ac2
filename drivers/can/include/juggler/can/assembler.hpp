#pragma once
// The receiving side of the CAN ball protocol without the socket: frames in (with their receive
// time on the HAL clock), checked samples out, every rejected frame or sample counted by reason,
// and the silent-tracker timeout. Pure value state in fixed arrays: no heap, no clock reads, no
// system calls, so the unit tests and the fuzzer (tests/fuzz/can_frame_fuzz.cpp) drive it with
// arbitrary frames. Every function is noexcept; one thread at a time.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/can/codec.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/latency_histogram.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::can {

/// What became of one frame. Frame-level rules first (id, DLC, CRC), then, when a frame completes
/// a sample, the sample's rules in this order. Each value has its own counter.
enum class Verdict : std::uint8_t {
  kAccepted,         ///< completed a sample that passed every check
  kPending,          ///< a good BallPos frame, waiting for its BallStatus
  kNoBall,           ///< a good sample with quality 0: the tracker is alive and sees no ball
  kUnknownId,        ///< not a configured tracker's id (also any 29-bit or remote frame)
  kWrongDlc,         ///< DLC other than 8
  kBadCrc,           ///< CRC-8 mismatch
  kPartial,          ///< half a sample: a BallStatus without its BallPos (same counter, within
                     ///< pair_window), or a BallPos whose BallStatus never came (counted when
                     ///< the next BallPos replaces it or it is older than pair_window)
  kRepeatedCounter,  ///< same counter as the tracker's previous sample
  kSkippedCounter,   ///< counter jumped by more than max_counter_jump: rejected, and the
                     ///< tracker's sequence restarts from it (the next in sequence passes)
  kBadValue,         ///< a field "not available" or out of its encoding (quality > 100, sigma 0)
  kLowQuality,       ///< quality (1..100) below min_quality_pct
  kImplausible,      ///< outside the workspace box or sigma above max_sigma_m
  kStale,            ///< older than max_age when received (age at send above max_age)
  kStampBackwards,   ///< capture time not after the tracker's previous accepted sample's
  kBadReceiveStamp,  ///< the kernel's receive stamp gave no age in [0, 1 s] (none, or the
                     ///< realtime clock stepped): the frame's time is unknown, so it is dropped
  kCount,
};
inline constexpr std::size_t kVerdictCount = static_cast<std::size_t>(Verdict::kCount);
[[nodiscard]] const char* to_string(Verdict v) noexcept;
/// True for the verdicts that reject data (every one but accepted, pending and no-ball).
[[nodiscard]] constexpr bool is_reject(Verdict v) noexcept {
  return v != Verdict::kAccepted && v != Verdict::kPending && v != Verdict::kNoBall;
}

inline constexpr std::size_t kMaxTrackers = 8;

struct AssemblerParams {
  std::uint32_t id_base = kDefaultIdBase;
  /// The tracker ids listened to (0..15), at most kMaxTrackers, no repeats.
  std::array<std::uint32_t, kMaxTrackers> tracker_ids{1};
  std::size_t tracker_count = 1;
  Nanos max_age_ns = 100'000'000;  ///< stale beyond this age at receipt (100 ms)
  /// The longest a BallPos waits for its BallStatus (100 ms); older, it is a partial sample.
  Nanos pair_window_ns = 100'000'000;
  double max_abs_position_m = 3.0;   ///< workspace box: |x|, |y|, |z| at most this (m)
  double max_sigma_m = 0.5;          ///< a sigma above this is not a measurement (m)
  std::uint8_t min_quality_pct = 1;  ///< samples below are rejected (kLowQuality); 0 is no ball
  /// A counter step of 2..this loses step-1 samples (counted) and passes; a bigger one is rejected.
  std::uint32_t max_counter_jump = 4;
  /// A tracker without a good frame pair for this long is silent (counted once per onset); its
  /// next sample may carry any counter (a resync, counted).
  Nanos silent_timeout_ns = 100'000'000;
};

/// A checked sample with what the wire said about it.
struct CanSample {
  hal::BallObservation obs;  ///< capture stamp on the HAL clock, seq = the unwrapped counter
  std::uint32_t tracker_id;
  std::uint8_t counter;
  std::uint8_t quality_pct;
  Nanos age_at_send_ns;  ///< as the tracker sent it
  Nanos receive_ns;      ///< HAL time the kernel received its BallPos frame
};

/// What the assembler remembers of one configured tracker.
struct TrackerState {
  std::uint32_t tracker_id = 0;
  bool pending = false;  ///< a BallPos waits for its BallStatus
  Frame pending_frame{};
  Nanos pending_receive_ns = 0;
  bool sequenced = false;  ///< a counter to compare the next sample's with
  std::uint8_t last_counter = 0;
  std::uint32_t seq = 0;  ///< unwrapped counter of the last good pair
  bool accepted_any = false;
  Nanos last_capture_ns = 0;  ///< of the last accepted sample
  Nanos last_good_ns = 0;     ///< receive time of the last good frame pair
  bool silent = false;
};

struct AssemblerCounters {
  std::array<std::uint64_t, kVerdictCount> by_verdict{};
  std::uint64_t frames = 0;           ///< data frames handed in
  std::uint64_t lost_samples = 0;     ///< samples missing in passed counter steps of 2..jump
  std::uint64_t resyncs = 0;          ///< samples taken with any counter after silence or a start
  std::uint64_t silent_timeouts = 0;  ///< onsets of silence, summed over trackers
  Nanos last_age_ns = 0;              ///< age at send of the newest accepted sample
  hal::LatencyHistogram age;          ///< age at send of every accepted sample
  [[nodiscard]] std::uint64_t count(Verdict v) const noexcept {
    return by_verdict[static_cast<std::size_t>(v)];
  }
  [[nodiscard]] std::uint64_t rejected() const noexcept;
};

/// The counts the run summary reports (`can_ball_*`), as `f(name, count)`: one per verdict (named
/// as `to_string` names it), then the assembler's own. Not for the loop.
template <class F>
void for_each_field(const AssemblerCounters& c, F&& f) {
  for (std::size_t v = 0; v < kVerdictCount; ++v)
    f(to_string(static_cast<Verdict>(v)), c.by_verdict[v]);
  hal::named_fields<"frames lost_samples resyncs silent_timeouts">(f, c.frames, c.lost_samples,
                                                                   c.resyncs, c.silent_timeouts);
}

class SampleAssembler {
 public:
  /// `params` must be valid (see valid_params); invalid ids are simply never matched.
  explicit SampleAssembler(const AssemblerParams& params = {}) noexcept;

  /// One data frame received at `receive_ns` (HAL clock). Writes `out` and returns kAccepted when
  /// the frame completes a good sample.
  [[nodiscard]] Verdict process(const Frame& frame, Nanos receive_ns, CanSample& out) noexcept;
  /// Counts a frame whose receive time is unknown (Verdict::kBadReceiveStamp).
  void note_bad_receive_stamp() noexcept;
  /// Starts every tracker's silence clock at `now_ns` (activation): a tracker that never speaks
  /// also times out.
  void start(Nanos now_ns) noexcept;
  /// Marks trackers without a good frame pair since `now_ns - silent_timeout` silent, drops a
  /// BallPos older than pair_window still waiting for its BallStatus (kPartial). Once per poll.
  void check_silence(Nanos now_ns) noexcept;

  [[nodiscard]] const AssemblerCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const AssemblerParams& params() const noexcept { return params_; }
  /// The state of configured tracker `tracker_id`, or nullptr if it is not configured.
  [[nodiscard]] const TrackerState* tracker(std::uint32_t tracker_id) const noexcept;
  [[nodiscard]] std::span<const TrackerState> trackers() const noexcept {
    return {tracks_.data(), params_.tracker_count};
  }
  /// True while any configured tracker is silent.
  [[nodiscard]] bool any_silent() const noexcept;

 private:
  Verdict complete(TrackerState& t, const Frame& status, Nanos receive_ns, CanSample& out) noexcept;
  Verdict count(Verdict v) noexcept;

  AssemblerParams params_;
  std::array<TrackerState, kMaxTrackers> tracks_{};
  AssemblerCounters counters_{};
};

/// An empty string when `p` is usable, else what is wrong (for the config reader's message).
[[nodiscard]] const char* invalid_params(const AssemblerParams& p) noexcept;

}  // namespace juggler::can
