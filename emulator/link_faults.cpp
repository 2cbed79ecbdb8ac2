#include "emulator/link_faults.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace juggler::emu {
namespace {

void check(bool ok, const char* field, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": expected " + expected);
}

}  // namespace

void validate(const LinkFaultParams& p) {
  auto prob = [](double v) { return v >= 0.0 && v <= 1.0; };
  check(prob(p.drop_probability), "drop_probability", "a probability in [0, 1]");
  check(prob(p.burst_probability), "burst_probability", "a probability in [0, 1]");
  check(p.burst_length >= 1.0 && p.burst_length < 1e9, "burst_length", "a mean length >= 1");
  check(p.delay_s >= 0.0 && p.delay_s <= 10.0, "delay_s", "a delay in [0, 10] s");
  check(p.jitter_s >= 0.0 && p.jitter_s <= 10.0, "jitter_s", "a jitter in [0, 10] s");
  check(prob(p.duplicate_probability), "duplicate_probability", "a probability in [0, 1]");
  check(prob(p.reorder_probability), "reorder_probability", "a probability in [0, 1]");
  check(p.reorder_hold_s >= 0.0 && p.reorder_hold_s <= 10.0, "reorder_hold_s",
        "a time in [0, 10] s");
  check(prob(p.corrupt_probability), "corrupt_probability", "a probability in [0, 1]");
  check(p.corrupt_bytes >= 1 && p.corrupt_bytes <= 1500, "corrupt_bytes", "a count in [1, 1500]");
  check(p.outage_s >= 0.0 && p.outage_s <= 1e6, "outage_s", "a duration >= 0 s");
  check(p.outage_at_s < 1e6, "outage_at_s", "a time below 1e6 s (negative: none)");
}

LinkImpairment::LinkImpairment(const LinkFaultParams& params, std::uint64_t seed)
    : params_(params), rng_(seed) {
  validate(params);
  transparent_ = params.drop_probability == 0.0 && params.burst_probability == 0.0 &&
                 params.delay_s == 0.0 && params.jitter_s == 0.0 &&
                 params.duplicate_probability == 0.0 && params.reorder_probability == 0.0 &&
                 params.corrupt_probability == 0.0 &&
                 !(params.outage_at_s >= 0.0 && params.outage_s > 0.0);
  if (params.outage_at_s >= 0.0 && params.outage_s > 0.0) {
    outage_from_ns_ = hal::to_nanos(params.outage_at_s);
    outage_to_ns_ = outage_from_ns_ + hal::to_nanos(params.outage_s);
  }
}

bool LinkImpairment::in_outage(hal::Nanos t_ns) const noexcept {
  return outage_from_ns_ >= 0 && t_ns >= outage_from_ns_ && t_ns < outage_to_ns_;
}

std::size_t LinkImpairment::earliest() const noexcept {
  std::size_t best = kNone;
  for (std::size_t i = 0; i < kCapacity && in_flight_ > 0; ++i) {
    const Slot& s = slots_[i];
    if (!s.used) continue;
    if (best == kNone || s.release_ns < slots_[best].release_ns ||
        (s.release_ns == slots_[best].release_ns && s.order < slots_[best].order)) {
      best = i;
    }
  }
  return best;
}

hal::Nanos LinkImpairment::next_release_ns() const noexcept {
  const std::size_t i = earliest();
  return i == kNone ? std::numeric_limits<hal::Nanos>::max() : slots_[i].release_ns;
}

void LinkImpairment::corrupt_bytes(std::span<std::uint8_t> bytes) noexcept {
  if (bytes.empty()) return;
  for (int k = 0; k < params_.corrupt_bytes; ++k) {
    const auto at = static_cast<std::size_t>(rng_.below(bytes.size()));
    const auto flip = static_cast<std::uint8_t>(1 + rng_.below(255));
    bytes[at] = static_cast<std::uint8_t>(bytes[at] ^ flip);
  }
}

void LinkImpairment::enqueue(std::span<const std::uint8_t> datagram, hal::Nanos release_ns,
                             bool corrupt) noexcept {
  if (in_flight_ == kCapacity) {
    ++stats_.dropped_overflow;
    return;
  }
  const auto free_slot =
      std::find_if(slots_.begin(), slots_.end(), [](const Slot& s) { return !s.used; });
  Slot& s = *free_slot;
  s.used = true;
  s.release_ns = release_ns;
  s.order = next_order_++;
  s.size = static_cast<std::uint16_t>(std::min(datagram.size(), kMaxDatagram));
  std::memcpy(s.bytes.data(), datagram.data(), s.size);
  if (corrupt) corrupt_bytes(std::span<std::uint8_t>(s.bytes.data(), s.size));
  ++in_flight_;
}

LinkImpairment::Fate LinkImpairment::decide(hal::Nanos now_ns) noexcept {
  // Draw every number for every datagram, whatever the outcome, so that changing one knob does
  // not reshuffle the others' decisions.
  const bool random_loss = rng_.chance(params_.drop_probability);
  const bool burst_begins = rng_.chance(params_.burst_probability);
  const bool burst_ends = rng_.chance(1.0 / params_.burst_length);
  const double jitter = rng_.uniform();
  const bool duplicate = rng_.chance(params_.duplicate_probability);
  const bool reorder = rng_.chance(params_.reorder_probability);
  const bool corrupt = rng_.chance(params_.corrupt_probability);

  Fate fate;
  if (in_outage(now_ns)) {
    ++stats_.dropped_outage;
    fate.lost = true;
    return fate;
  }
  if (!bad_state_ && burst_begins) {
    bad_state_ = true;
    ++stats_.bursts;
  }
  if (bad_state_) {
    ++stats_.dropped_burst;
    if (burst_ends) bad_state_ = false;
    fate.lost = true;
    return fate;
  }
  if (random_loss) {
    ++stats_.dropped_random;
    fate.lost = true;
    return fate;
  }
  fate.delay_ns = hal::to_nanos(params_.delay_s + jitter * params_.jitter_s);
  if (reorder) {
    fate.delay_ns += hal::to_nanos(params_.reorder_hold_s);
    ++stats_.reordered;
  }
  if (fate.delay_ns > 0) ++stats_.delayed;
  fate.corrupt = corrupt;
  if (corrupt) ++stats_.corrupted;
  fate.duplicate = duplicate;
  if (duplicate) ++stats_.duplicated;
  return fate;
}

void LinkImpairment::submit(std::span<const std::uint8_t> datagram, hal::Nanos now_ns) noexcept {
  ++stats_.submitted;
  if (transparent_) {
    enqueue(datagram, now_ns, false);
    return;
  }
  const Fate fate = decide(now_ns);
  if (fate.lost) return;
  enqueue(datagram, now_ns + fate.delay_ns, fate.corrupt);
  if (fate.duplicate) enqueue(datagram, now_ns + fate.delay_ns, fate.corrupt);
}

bool LinkImpairment::pass_in_place(std::span<std::uint8_t> datagram, hal::Nanos now_ns) noexcept {
  ++stats_.submitted;
  if (transparent_) {
    ++stats_.delivered;
    return true;
  }
  const Fate fate = decide(now_ns);
  if (fate.lost) return false;
  if (fate.corrupt) corrupt_bytes(datagram);
  ++stats_.delivered;
  return true;
}

}  // namespace juggler::emu
