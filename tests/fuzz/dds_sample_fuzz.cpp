// libFuzzer target for the DDS ball sample check (drivers/dds/sample_check.hpp): arbitrary bytes
// become a parameter set and a stream of samples with receive times; the filter must never crash
// or overflow (UBSan) and every accepted sample must satisfy the rules, checked here:
// finite and inside the box, sigma in (0, max], age in [-future tolerance, max age], per tracker a
// forward sequence, a non-decreasing raw stamp and (estimated clock) a strictly increasing mapped
// stamp unless it is a restart; a tracker id outside the configured ones is always and only
// `foreign_tracker`; the counters add up;
// check_sample is pure (same input, same output).
#include <cmath>
#include <cstdint>
#include <map>

#include "juggler/dds/sample_check.hpp"

#include "fuzz_input.hpp"

namespace {

using juggler::dds::CheckResult;
using juggler::dds::RawBallSample;
using juggler::dds::SampleCheckParams;
using juggler::dds::SampleFilter;
using juggler::dds::TrackerClock;
using juggler::dds::Verdict;
using juggler::fuzz::Reader;
using juggler::fuzz::require;
using juggler::hal::Nanos;

struct Last {
  std::uint32_t seq;
  Nanos raw;
};
struct Passed {
  Nanos hal;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  std::uint8_t flags = 0, sync = 0;
  std::uint16_t jump = 0;
  if (!in.get(flags) || !in.get(sync) || !in.get(jump)) return 0;
  SampleCheckParams params;
  params.clock = (flags & 1) ? TrackerClock::kSameAsHal : TrackerClock::kEstimate;
  params.clock_sync_samples = sync % 16;
  params.restart_min_jump = 1u + jump;
  if (flags & 2) params.max_drift_ppm = 0.0;
  // Trackers 1..n are configured (n = 8 - flags bits 3-5: 8 down to 1), the rest of the 12 ids
  // seen (0 and above n) are foreign.
  params.tracker_ids.count = 8u - ((flags >> 3) & 7u);
  for (std::size_t i = 0; i < params.tracker_ids.count; ++i) {
    params.tracker_ids.ids[i] = static_cast<std::uint32_t>(i + 1);
  }
  SampleFilter filter(params);

  Nanos receive = 1'000'000'000;
  std::map<std::uint32_t, Last> last;
  std::map<std::uint32_t, Passed> passed;  // per tracker, since its last restart
  std::uint64_t processed = 0;
  // Per sample: tracker (1), receive advance (4), seq (4), capture (8), position (24), sigma (4).
  for (;;) {
    std::uint8_t tracker = 0;
    std::uint32_t advance = 0;
    RawBallSample s{};
    if (!in.get(tracker) || !in.get(advance) || !in.get(s.seq) || !in.get(s.capture_ns) ||
        !in.get(s.position_m) || !in.get(s.sigma_m)) {
      break;
    }
    s.tracker_id = tracker % 12u;  // more ids than track slots
    receive += advance;            // the HAL clock is monotonic
    // Stamps near the HAL clock are the interesting case: half the time take the capture as an
    // offset from the receive time.
    if (flags & 4) s.capture_ns = receive - (s.capture_ns & 0x3fffffff);

    // Purity: the same input gives the same output.
    const juggler::dds::TrackState* t = filter.track(s.tracker_id);
    const juggler::dds::TrackState base = t ? *t : juggler::dds::TrackState{};
    const CheckResult a = juggler::dds::check_sample(base, s, receive, params);
    const CheckResult b = juggler::dds::check_sample(base, s, receive, params);
    require(a.verdict == b.verdict && a.age_ns == b.age_ns && a.restart == b.restart &&
            a.next.last_seq == b.next.last_seq && a.next.clock.offset_ns == b.next.clock.offset_ns);

    juggler::hal::BallObservation obs{};
    const std::uint64_t restarts_before = filter.counters().restarts;
    const Verdict v = filter.process(s, receive, obs);
    ++processed;
    require(static_cast<std::size_t>(v) < static_cast<std::size_t>(Verdict::kCount));
    require(v == a.verdict);
    // Only a configured tracker gets past the check, and a foreign one never gets further.
    require(params.tracker_ids.contains(s.tracker_id) == (v != Verdict::kForeignTracker));
    const bool restarted = filter.counters().restarts != restarts_before;
    if (juggler::dds::updates_track(v)) {
      auto it = last.find(s.tracker_id);
      if (it != last.end() && !restarted) {
        require(static_cast<std::int32_t>(s.seq - it->second.seq) > 0);
        require(s.capture_ns >= it->second.raw);
      }
      last[s.tracker_id] = Last{s.seq, s.capture_ns};
    }
    if (juggler::dds::accepted(v)) {
      for (int i = 0; i < 3; ++i) {
        require(std::isfinite(obs.position_m[static_cast<std::size_t>(i)]));
        require(std::abs(obs.position_m[static_cast<std::size_t>(i)]) <= params.max_abs_position_m);
      }
      require(obs.sigma_m > 0.0f && static_cast<double>(obs.sigma_m) <= params.max_sigma_m);
      require(obs.seq == s.seq);
      const Nanos age = filter.counters().last_age_ns;
      require(age <= params.max_age_ns && age >= -params.future_tolerance_ns);
      if (params.clock == TrackerClock::kSameAsHal) require(obs.capture_stamp_ns == s.capture_ns);
      // Passed samples of a track have strictly increasing HAL stamps (estimated clock).
      auto it = passed.find(s.tracker_id);
      if (params.clock == TrackerClock::kEstimate && it != passed.end() && !restarted) {
        require(obs.capture_stamp_ns > it->second.hal);
      }
      passed[s.tracker_id] = Passed{obs.capture_stamp_ns};
    }
    if (restarted && !juggler::dds::accepted(v)) passed.erase(s.tracker_id);
  }
  std::uint64_t sum = 0;
  for (auto c : filter.counters().by_verdict) sum += c;
  require(sum == processed);
  return 0;
}
