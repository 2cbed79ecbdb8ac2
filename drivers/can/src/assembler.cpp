#include "juggler/can/assembler.hpp"

#include <cmath>

namespace juggler::can {

const char* to_string(Verdict v) noexcept {
  switch (v) {
    case Verdict::kAccepted: return "accepted";
    case Verdict::kPending: return "pending";
    case Verdict::kNoBall: return "no_ball";
    case Verdict::kUnknownId: return "unknown_id";
    case Verdict::kWrongDlc: return "wrong_dlc";
    case Verdict::kBadCrc: return "bad_crc";
    case Verdict::kPartial: return "partial";
    case Verdict::kRepeatedCounter: return "repeated_counter";
    case Verdict::kSkippedCounter: return "skipped_counter";
    case Verdict::kBadValue: return "bad_value";
    case Verdict::kLowQuality: return "low_quality";
    case Verdict::kImplausible: return "implausible";
    case Verdict::kStale: return "stale";
    case Verdict::kStampBackwards: return "stamp_backwards";
    case Verdict::kBadReceiveStamp: return "bad_receive_stamp";
    case Verdict::kCount: break;
  }
  return "?";
}

std::uint64_t AssemblerCounters::rejected() const noexcept {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < kVerdictCount; ++i) {
    if (is_reject(static_cast<Verdict>(i))) n += by_verdict[i];
  }
  return n;
}

const char* invalid_params(const AssemblerParams& p) noexcept {
  if (!valid_id_base(p.id_base))
    return "id_base must be even and leave room for 16 trackers below 0x800";
  if (p.tracker_count == 0 || p.tracker_count > kMaxTrackers) return "between 1 and 8 tracker ids";
  for (std::size_t i = 0; i < p.tracker_count; ++i) {
    if (p.tracker_ids[i] > kMaxTrackerId) return "tracker ids must be 0..15";
    for (std::size_t j = 0; j < i; ++j) {
      if (p.tracker_ids[j] == p.tracker_ids[i]) return "tracker ids must not repeat";
    }
  }
  if (p.max_age_ns <= 0 || p.silent_timeout_ns <= 0 || p.pair_window_ns <= 0) {
    return "max_age, pair_window and silent_timeout must be positive";
  }
  if (p.max_counter_jump < 1 || p.max_counter_jump > 127) return "max_counter_jump must be 1..127";
  return "";
}

SampleAssembler::SampleAssembler(const AssemblerParams& params) noexcept : params_(params) {
  if (params_.tracker_count > kMaxTrackers) params_.tracker_count = kMaxTrackers;
  for (std::size_t i = 0; i < params_.tracker_count; ++i)
    tracks_[i].tracker_id = params_.tracker_ids[i];
}

const TrackerState* SampleAssembler::tracker(std::uint32_t tracker_id) const noexcept {
  for (std::size_t i = 0; i < params_.tracker_count; ++i) {
    if (tracks_[i].tracker_id == tracker_id) return &tracks_[i];
  }
  return nullptr;
}

bool SampleAssembler::any_silent() const noexcept {
  for (std::size_t i = 0; i < params_.tracker_count; ++i) {
    if (tracks_[i].silent) return true;
  }
  return false;
}

Verdict SampleAssembler::count(Verdict v) noexcept {
  ++counters_.by_verdict[static_cast<std::size_t>(v)];
  return v;
}

void SampleAssembler::note_bad_receive_stamp() noexcept { (void)count(Verdict::kBadReceiveStamp); }

void SampleAssembler::start(Nanos now_ns) noexcept {
  for (std::size_t i = 0; i < params_.tracker_count; ++i) {
    tracks_[i].last_good_ns = now_ns;
    tracks_[i].silent = false;
  }
}

void SampleAssembler::check_silence(Nanos now_ns) noexcept {
  for (std::size_t i = 0; i < params_.tracker_count; ++i) {
    TrackerState& t = tracks_[i];
    if (t.pending && now_ns - t.pending_receive_ns > params_.pair_window_ns) {
      t.pending = false;
      (void)count(Verdict::kPartial);
    }
    if (!t.silent && now_ns - t.last_good_ns > params_.silent_timeout_ns) {
      t.silent = true;
      t.sequenced = false;  // after silence any counter starts the sequence again
      ++counters_.silent_timeouts;
    }
  }
}

Verdict SampleAssembler::process(const Frame& f, Nanos receive_ns, CanSample& out) noexcept {
  ++counters_.frames;
  if ((f.id & (kEffFlag | kRtrFlag | kErrFlag)) != 0 || f.id < params_.id_base) {
    return count(Verdict::kUnknownId);
  }
  const std::uint32_t offset = f.id - params_.id_base;
  const std::uint32_t tracker_id = offset / 2;
  const bool is_status = offset % 2 == 1;
  TrackerState* t = nullptr;
  for (std::size_t i = 0; i < params_.tracker_count; ++i) {
    if (tracks_[i].tracker_id == tracker_id && offset / 2 <= kMaxTrackerId) t = &tracks_[i];
  }
  if (t == nullptr) return count(Verdict::kUnknownId);
  if (f.dlc != kDlc) return count(Verdict::kWrongDlc);
  if (frame_crc(f.id, f.data) != f.data[0]) return count(Verdict::kBadCrc);

  if (!is_status) {
    if (t->pending) (void)count(Verdict::kPartial);  // its BallStatus never came
    t->pending = true;
    t->pending_frame = f;
    t->pending_receive_ns = receive_ns;
    return count(Verdict::kPending);
  }
  if (!t->pending || t->pending_frame.data[1] != f.data[1] ||
      receive_ns - t->pending_receive_ns > params_.pair_window_ns) {
    // A BallStatus without its BallPos. A waiting BallPos of another sample stays: its own
    // BallStatus may still come (frames of one sample are never mixed).
    return count(Verdict::kPartial);
  }
  t->pending = false;
  return count(complete(*t, f, receive_ns, out));
}

Verdict SampleAssembler::complete(TrackerState& t, const Frame& status, Nanos receive_ns,
                                  CanSample& out) noexcept {
  const RawSample r = raw_fields(t.tracker_id, t.pending_frame, status);
  const Nanos pos_receive_ns = t.pending_receive_ns;
  (void)receive_ns;

  // The counter: a good frame pair, whatever its content, takes its place in the sequence.
  if (t.sequenced) {
    const auto step = static_cast<std::uint8_t>(r.counter - t.last_counter);
    if (step == 0) return Verdict::kRepeatedCounter;
    if (step > params_.max_counter_jump) {
      t.last_counter = r.counter;
      t.seq += step;
      t.last_good_ns = pos_receive_ns;
      t.silent = false;
      return Verdict::kSkippedCounter;
    }
    counters_.lost_samples += step - 1u;
    t.seq += step;
  } else {
    ++counters_.resyncs;
    t.seq = t.accepted_any ? t.seq + 1 : r.counter;
    t.sequenced = true;
  }
  t.last_counter = r.counter;
  t.last_good_ns = pos_receive_ns;
  t.silent = false;

  bool position_available = true;
  for (std::int16_t p : r.position)
    position_available = position_available && p != kPositionNotAvailable;
  if (r.quality > kMaxQualityPct || r.age == kU16NotAvailable) return Verdict::kBadValue;
  if (r.quality == 0) return Verdict::kNoBall;
  if (!position_available || r.sigma == 0 || r.sigma == kU16NotAvailable) return Verdict::kBadValue;
  if (r.quality < params_.min_quality_pct) return Verdict::kLowQuality;

  CanSample s{};
  for (std::size_t k = 0; k < 3; ++k) {
    s.obs.position_m.v[k] = static_cast<double>(r.position[k]) * kPositionLsbM;
    if (std::abs(s.obs.position_m.v[k]) > params_.max_abs_position_m) return Verdict::kImplausible;
  }
  const double sigma_m = static_cast<double>(r.sigma) * kSigmaLsbM;
  if (sigma_m > params_.max_sigma_m) return Verdict::kImplausible;
  s.obs.sigma_m = static_cast<float>(sigma_m);
  s.age_at_send_ns = static_cast<Nanos>(r.age) * kAgeLsbNs;
  if (s.age_at_send_ns > params_.max_age_ns) return Verdict::kStale;
  // Capture on the HAL clock: the BallPos frame's kernel receive time less the age the tracker
  // stamped (the bus's own delay, one frame time, stays in: docs/protocol.md).
  s.obs.capture_stamp_ns = pos_receive_ns - s.age_at_send_ns;
  if (t.accepted_any && s.obs.capture_stamp_ns <= t.last_capture_ns)
    return Verdict::kStampBackwards;

  s.obs.seq = t.seq;
  s.tracker_id = t.tracker_id;
  s.counter = r.counter;
  s.quality_pct = r.quality;
  s.receive_ns = pos_receive_ns;
  t.accepted_any = true;
  t.last_capture_ns = s.obs.capture_stamp_ns;
  counters_.last_age_ns = s.age_at_send_ns;
  counters_.age.add(s.age_at_send_ns);
  out = s;
  return Verdict::kAccepted;
}

}  // namespace juggler::can
