#include "juggler/dds/sample_check.hpp"

#include <cmath>
#include <limits>

namespace juggler::dds {

const char* to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::kAccepted: return "accepted";
    case Verdict::kRestart: return "restart";
    case Verdict::kClockSync: return "clock_sync";
    case Verdict::kClockStep: return "clock_step";
    case Verdict::kNonFinite: return "non_finite";
    case Verdict::kImplausible: return "implausible";
    case Verdict::kStale: return "stale";
    case Verdict::kFuture: return "future";
    case Verdict::kDuplicate: return "duplicate";
    case Verdict::kOutOfOrder: return "out_of_order";
    case Verdict::kStampBackwards: return "stamp_backwards";
    case Verdict::kForeignTracker: return "foreign_tracker";
    case Verdict::kCount: break;
  }
  return "?";
}

namespace {
// Saturating arithmetic: stamps come from the wire and may be anything.
Nanos sat_sub(Nanos a, Nanos b) noexcept {
  Nanos r;
  if (__builtin_sub_overflow(a, b, &r))
    return b < 0 ? std::numeric_limits<Nanos>::max() : std::numeric_limits<Nanos>::min();
  return r;
}
Nanos sat_add(Nanos a, Nanos b) noexcept {
  Nanos r;
  if (__builtin_add_overflow(a, b, &r))
    return b > 0 ? std::numeric_limits<Nanos>::max() : std::numeric_limits<Nanos>::min();
  return r;
}
}  // namespace

void ClockMapper::observe(Nanos capture_ns, Nanos receive_ns, double max_drift_ppm) noexcept {
  const Nanos d = sat_sub(receive_ns, capture_ns);
  if (!locked) {
    locked = true;
    offset_ns = first_offset_ns = d;
    first_receive_ns = last_receive_ns = receive_ns;
    return;
  }
  // Let the estimate creep up at the largest drift we follow, then take any new minimum at once.
  const Nanos elapsed = receive_ns > last_receive_ns ? receive_ns - last_receive_ns : 0;
  const double rise = static_cast<double>(elapsed) * max_drift_ppm * 1e-6;
  const Nanos rise_ns = rise < 9e18 ? static_cast<Nanos>(rise) : std::numeric_limits<Nanos>::max();
  const Nanos ceiling = sat_add(offset_ns, rise_ns);
  offset_ns = d < ceiling ? d : ceiling;
  if (receive_ns > last_receive_ns) last_receive_ns = receive_ns;
}

Nanos ClockMapper::to_hal(Nanos capture_ns) const noexcept {
  return sat_add(capture_ns, offset_ns);
}

double ClockMapper::drift_ppm() const noexcept {
  const Nanos span = last_receive_ns - first_receive_ns;
  if (!locked || span < hal::kNanosPerSecond) return 0.0;
  return static_cast<double>(sat_sub(offset_ns, first_offset_ns)) / static_cast<double>(span) * 1e6;
}

CheckResult check_sample(const TrackState& track, const RawBallSample& s, Nanos receive_ns,
                         const SampleCheckParams& p) noexcept {
  CheckResult r{Verdict::kAccepted, track, {}, 0, false};
  auto reject = [&](Verdict v) {
    r.verdict = v;
    r.next = track;
    r.restart = false;  // a rejected sample changes nothing, a restart included
    return r;
  };

  // A tracker nobody configured is not judged at all: its data must not reach a track.
  if (!p.tracker_ids.contains(s.tracker_id)) return reject(Verdict::kForeignTracker);
  const bool finite = std::isfinite(s.position_m[0]) && std::isfinite(s.position_m[1]) &&
                      std::isfinite(s.position_m[2]) && std::isfinite(s.sigma_m);
  if (!finite) return reject(Verdict::kNonFinite);
  for (double x : s.position_m) {
    if (std::abs(x) > p.max_abs_position_m) return reject(Verdict::kImplausible);
  }
  if (!(s.sigma_m > 0.0f) || static_cast<double>(s.sigma_m) > p.max_sigma_m) {
    return reject(Verdict::kImplausible);
  }

  TrackState& next = r.next;
  const bool estimate = p.clock == TrackerClock::kEstimate;
  if (!track.active) {
    next = TrackState{};
    next.active = true;
    next.tracker_id = s.tracker_id;
    next.sync_left = estimate ? p.clock_sync_samples : 0;
  } else {
    // Serial-number arithmetic: the counter may wrap.
    const auto step = static_cast<std::int32_t>(s.seq - track.last_seq);
    if (step == 0) return reject(Verdict::kDuplicate);
    if (step < 0) {
      const std::uint32_t back = track.last_seq - s.seq;
      const Nanos quiet = sat_sub(receive_ns, track.last_accept_receive_ns);
      if (back < p.restart_min_jump && quiet < p.restart_gap_ns)
        return reject(Verdict::kOutOfOrder);
      // The tracker started over: forget its sequence and clock and let the estimator
      // re-initialise.
      r.verdict = Verdict::kRestart;
      r.restart = true;
      next = TrackState{};
      next.active = true;
      next.tracker_id = s.tracker_id;
      next.sync_left = estimate ? p.clock_sync_samples : 0;
    } else if (s.capture_ns < track.last_capture_ns) {
      return reject(Verdict::kStampBackwards);
    }
  }

  Nanos capture_hal = s.capture_ns;
  if (estimate) {
    ClockMapper mapper = next.clock;
    mapper.observe(s.capture_ns, receive_ns, p.max_drift_ppm);
    capture_hal = mapper.to_hal(s.capture_ns);
    next.clock = mapper;
  }
  r.age_ns = sat_sub(receive_ns, capture_hal);
  if (r.age_ns > p.max_age_ns) {
    // The clock estimate keeps what it learnt only from a sample that is used: a stale one must
    // not move it (it can only raise the estimate, and slowly, but it would still be wrong).
    const Nanos age = r.age_ns;
    r = reject(Verdict::kStale);
    r.age_ns = age;
    return r;
  }
  if (r.age_ns < -p.future_tolerance_ns) {
    const Nanos age = r.age_ns;
    r = reject(Verdict::kFuture);
    r.age_ns = age;
    return r;
  }

  // Held back while the clock locks; only samples received at distinct times count, since a
  // batch taken in one poll shares one receive time and teaches the minimum nothing new.
  if (next.sync_left > 0) {
    if (!track.active || r.restart || receive_ns != track.last_accept_receive_ns) --next.sync_left;
    r.verdict = Verdict::kClockSync;
  } else if (next.passed_any && capture_hal <= next.last_passed_hal_ns) {
    // The offset estimate just fell by more than the time between two samples (the earlier
    // ones were mapped late). Keep what the estimate learnt, pass nothing that would go back.
    r.verdict = Verdict::kClockStep;
  } else {
    next.passed_any = true;
    next.last_passed_hal_ns = capture_hal;
  }
  next.last_seq = s.seq;
  next.last_capture_ns = s.capture_ns;
  next.last_accept_receive_ns = receive_ns;
  r.obs.capture_stamp_ns = capture_hal;
  r.obs.seq = s.seq;
  for (int i = 0; i < 3; ++i) r.obs.position_m.v[i] = s.position_m[i];
  r.obs.sigma_m = s.sigma_m;
  return r;
}

std::uint64_t SampleCounters::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < by_verdict.size(); ++i) {
    const auto v = static_cast<Verdict>(i);
    if (!updates_track(v)) n += by_verdict[i];
  }
  return n;
}

const TrackState* SampleFilter::track(std::uint32_t tracker_id) const noexcept {
  const int i = params_.tracker_ids.index_of(tracker_id);
  if (i < 0 || !tracks_[static_cast<std::size_t>(i)].active) return nullptr;
  return &tracks_[static_cast<std::size_t>(i)];
}

Verdict SampleFilter::process(const RawBallSample& sample, Nanos receive_ns,
                              hal::BallObservation& out) noexcept {
  // Each configured id owns its slot; any other id is rejected by check_sample before it is
  // looked at, so it can neither take a slot nor touch a track.
  const int i = params_.tracker_ids.index_of(sample.tracker_id);
  static const TrackState kUnseen{};
  TrackState* slot = i >= 0 ? &tracks_[static_cast<std::size_t>(i)] : nullptr;
  const CheckResult r =
      check_sample(slot != nullptr ? *slot : kUnseen, sample, receive_ns, params_);
  const Verdict v = r.verdict;
  if (r.restart) ++counters_.restarts;
  if (slot != nullptr && updates_track(v)) {
    if (!slot->active) ++counters_.new_tracks;
    *slot = r.next;
  }
  if (accepted(v)) {
    out = r.obs;
    counters_.last_raw_capture_ns = sample.capture_ns;
    counters_.last_receive_ns = receive_ns;
    counters_.last_age_ns = r.age_ns;
    counters_.age.add(r.age_ns);
  }
  ++counters_.by_verdict[static_cast<std::size_t>(v)];
  return v;
}

}  // namespace juggler::dds
