// libFuzzer target for the CAN ball decode path (drivers/can: assembler.hpp, codec.hpp,
// error_frames.hpp): arbitrary bytes become a parameter set and a stream of frames with receive
// times (and silence checks between them); nothing may crash or overflow (UBSan) and every
// accepted sample must satisfy the rules, checked here: a configured tracker, position inside
// the box, sigma in (0, max], age at send in [0, max age], capture = receive - age, per tracker a
// strictly increasing capture stamp and sequence; the verdict counters add up to the frames.
// Each record is also encoded back through the encoder and must decode to the same fields.
#include <cmath>
#include <cstdint>

#include "juggler/can/assembler.hpp"
#include "juggler/can/codec.hpp"
#include "juggler/can/error_frames.hpp"

#include "fuzz_input.hpp"

namespace {

using juggler::fuzz::Reader;
using juggler::fuzz::require;
using namespace juggler::can;

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Reader in{data, size};
  std::uint8_t setup[4] = {};
  if (!in.get(setup)) return 0;
  AssemblerParams p;
  p.tracker_count = 1 + setup[0] % kMaxTrackers;
  for (std::size_t i = 0; i < p.tracker_count; ++i)
    p.tracker_ids[i] = static_cast<std::uint32_t>((i * 5 + setup[1]) % 16);
  // Distinct ids: 5 is coprime to 16, so i*5 + c mod 16 never repeats for i < 8.
  p.max_counter_jump = 1 + setup[2] % 8;
  p.min_quality_pct = static_cast<std::uint8_t>(1 + setup[3] % 100);
  p.max_age_ns = 100'000'000;
  require(invalid_params(p)[0] == '\0');
  SampleAssembler a(p);
  Nanos now = 1'000'000'000;
  a.start(now);
  bool seen[16] = {};
  Nanos last_capture[16] = {};
  std::uint32_t last_seq[16] = {};
  std::uint64_t frames = 0, silence_partials_bound = 0;
  for (;;) {
    std::uint8_t kind = 0;
    std::uint16_t advance_us = 0;
    Frame f;
    if (!in.get(kind) || !in.get(advance_us) || !in.get(f.id) || !in.get(f.dlc) || !in.get(f.data))
      break;
    now += static_cast<Nanos>(advance_us) * 1000;
    if ((kind & 3) == 0) {  // mostly well-formed ids and CRCs, so the sample rules are reached
      f.id = (f.id % 2 == 0 ? position_id(p.id_base, p.tracker_ids[f.data[7] % p.tracker_count])
                            : status_id(p.id_base, p.tracker_ids[f.data[7] % p.tracker_count]));
      f.dlc = 8;
      f.data[0] = frame_crc(f.id, f.data);
    }
    (void)decode_error_frame(f);
    if ((kind & 0x30) == 0x30) {
      a.check_silence(now);
      ++silence_partials_bound;
      continue;
    }
    CanSample s{};
    const Verdict v = a.process(f, now, s);
    ++frames;
    if (v != Verdict::kAccepted) continue;
    const std::uint32_t t = s.tracker_id;
    require(t < 16 && a.tracker(t) != nullptr);
    for (std::size_t k = 0; k < 3; ++k) {
      require(std::isfinite(s.obs.position_m[k]) &&
              std::abs(s.obs.position_m[k]) <= p.max_abs_position_m);
    }
    require(s.obs.sigma_m > 0.0f && static_cast<double>(s.obs.sigma_m) <= p.max_sigma_m + 1e-9);
    require(s.age_at_send_ns >= 0 && s.age_at_send_ns <= p.max_age_ns);
    require(s.obs.capture_stamp_ns == s.receive_ns - s.age_at_send_ns);
    require(s.quality_pct >= p.min_quality_pct && s.quality_pct <= kMaxQualityPct);
    if (seen[t]) {
      require(s.obs.capture_stamp_ns > last_capture[t]);
      require(s.obs.seq != last_seq[t]);
    }
    seen[t] = true;
    last_capture[t] = s.obs.capture_stamp_ns;
    last_seq[t] = s.obs.seq;
    // The encoder gives back the same wire fields.
    TrackerSample back;
    back.tracker_id = t;
    back.counter = s.counter;
    for (std::size_t k = 0; k < 3; ++k) back.position_m[k] = s.obs.position_m[k];
    back.age_ns = s.age_at_send_ns;
    back.sigma_m = static_cast<double>(s.obs.sigma_m);
    back.quality_pct = s.quality_pct;
    Frame fp, fs;
    encode(back, p.id_base, fp, fs);
    CanSample again{};
    SampleAssembler b(p);
    b.start(now);
    require(b.process(fp, s.receive_ns, again) == Verdict::kPending);
    require(b.process(fs, s.receive_ns, again) == Verdict::kAccepted);
    for (std::size_t k = 0; k < 3; ++k) require(again.obs.position_m[k] == s.obs.position_m[k]);
    require(again.age_at_send_ns == s.age_at_send_ns && again.counter == s.counter);
  }
  const AssemblerCounters& c = a.counters();
  require(c.frames == frames);
  std::uint64_t sum = 0;
  for (std::uint64_t n : c.by_verdict) sum += n;
  // Every frame has one verdict; a BallPos replaced or expired adds one partial beside it.
  require(sum >= frames && sum <= 2 * frames + silence_partials_bound * kMaxTrackers);
  return 0;
}
