#pragma once
// Seeded impairment of one direction of the FRI link: loss (random and in bursts, after
// Gilbert-Elliott), delay and jitter, duplicates, reordering, corrupted bytes and an outage.
//
// The emulator offers every datagram it would send (robot -> client) or has received
// (client -> robot) with `submit`; the layer decides its fate and keeps the survivors in a
// fixed, time-ordered queue; the emulator loop calls `release` to get those whose time has come.
// Pure and deterministic: time comes in as an argument, randomness from the seed. Nothing here
// allocates after construction; `submit` and `release` are noexcept.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "emulator/random.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::emu {

/// Every knob defaults to "no impairment".
struct LinkFaultParams {
  /// Chance that a datagram is lost outside a burst (the Gilbert-Elliott "good" state).
  double drop_probability = 0.0;
  /// Chance per datagram that a loss burst begins (good -> bad).
  double burst_probability = 0.0;
  /// Mean number of datagrams lost in one burst (>= 1); each datagram in the bad state is lost
  /// and ends the burst with probability 1 / burst_length (geometric lengths).
  double burst_length = 1.0;
  /// Fixed extra delay of every datagram (s).
  double delay_s = 0.0;
  /// Extra delay uniform in [0, jitter_s] on top of `delay_s` (s). Jitter larger than the spacing
  /// of datagrams reorders them, as on a real network.
  double jitter_s = 0.0;
  /// Chance that a datagram is delivered twice (the copy right after the original).
  double duplicate_probability = 0.0;
  /// Chance that a datagram is held back by `reorder_hold_s` so that later ones overtake it.
  double reorder_probability = 0.0;
  double reorder_hold_s = 0.0015;
  /// Chance that a datagram has `corrupt_bytes` of its bytes changed (XOR with a non-zero byte at
  /// random positions).
  double corrupt_probability = 0.0;
  int corrupt_bytes = 1;
  /// Every datagram submitted or due for release in [outage_at_s, outage_at_s + outage_s) is
  /// lost. outage_at_s < 0: no outage. Times on the caller's clock (s).
  double outage_at_s = -1.0;
  double outage_s = 0.0;
};

/// Throws std::invalid_argument naming the first bad field (probabilities in [0, 1], lengths >= 1,
/// times >= 0).
void validate(const LinkFaultParams& p);

struct LinkFaultStats {
  std::uint64_t submitted = 0;
  std::uint64_t delivered = 0;         ///< handed to the sink by release (duplicates included)
  std::uint64_t dropped_random = 0;    ///< lost in the good state
  std::uint64_t dropped_burst = 0;     ///< lost in a burst
  std::uint64_t bursts = 0;            ///< bursts begun
  std::uint64_t dropped_outage = 0;    ///< lost to the outage (at submit or at release)
  std::uint64_t dropped_overflow = 0;  ///< lost because the queue was full
  std::uint64_t duplicated = 0;
  std::uint64_t reordered = 0;  ///< held back on purpose
  std::uint64_t corrupted = 0;
  std::uint64_t delayed = 0;  ///< released with any added delay
};

/// The fields the emulator's summary reports (`fault_to_client_*`, `fault_to_robot_*`), in its
/// order, as `f(name, value)`; `submitted` and `delivered` are diagnostics, not in it.
template <class F>
void for_each_field(const LinkFaultStats& s, F&& f) {
  hal::named_fields<
      "dropped_random dropped_burst bursts dropped_outage dropped_overflow duplicated "
      "reordered corrupted delayed">(f, s.dropped_random, s.dropped_burst, s.bursts,
                                     s.dropped_outage, s.dropped_overflow, s.duplicated,
                                     s.reordered, s.corrupted, s.delayed);
}

class LinkImpairment {
 public:
  static constexpr std::size_t kMaxDatagram = 1500;
  static constexpr std::size_t kCapacity = 256;  ///< datagrams in flight

  /// Throws std::invalid_argument for bad params (see validate).
  LinkImpairment(const LinkFaultParams& params, std::uint64_t seed);

  /// True when every knob is off: the caller may bypass the layer entirely.
  [[nodiscard]] bool transparent() const noexcept { return transparent_; }

  /// Offers one datagram at `now_ns` (the caller's clock). Datagrams longer than kMaxDatagram are
  /// truncated to it. Never blocks or allocates.
  void submit(std::span<const std::uint8_t> datagram, hal::Nanos now_ns) noexcept;

  /// For a path where datagrams cannot be held back (the FRI server's receive side): decides loss
  /// (random, burst, outage) and corruption now and corrupts `datagram` in place. Returns false
  /// when the datagram is lost. Delay, jitter, duplicates and reordering need a queue and do not
  /// apply here (`supports_in_place` says whether the params ask for any). Counted like submit.
  [[nodiscard]] bool pass_in_place(std::span<std::uint8_t> datagram, hal::Nanos now_ns) noexcept;
  /// False when the params ask for delay, jitter, duplicates or reordering.
  [[nodiscard]] static bool supports_in_place(const LinkFaultParams& p) noexcept {
    return p.delay_s == 0.0 && p.jitter_s == 0.0 && p.duplicate_probability == 0.0 &&
           p.reorder_probability == 0.0;
  }

  /// Hands every queued datagram whose release time is at or before `now_ns` to
  /// `deliver(std::span<const std::uint8_t>)`, earliest first (ties in submit order). Returns how
  /// many were delivered. Never allocates.
  template <class Deliver>
  int release(hal::Nanos now_ns, Deliver&& deliver) noexcept {
    int n = 0;
    for (;;) {
      const std::size_t i = earliest();
      if (i == kNone || slots_[i].release_ns > now_ns) break;
      Slot& s = slots_[i];
      s.used = false;
      --in_flight_;
      if (in_outage(s.release_ns)) {
        ++stats_.dropped_outage;
        continue;
      }
      ++stats_.delivered;
      ++n;
      deliver(std::span<const std::uint8_t>(s.bytes.data(), s.size));
    }
    return n;
  }

  /// Release time of the earliest queued datagram, or the largest Nanos when none is queued.
  [[nodiscard]] hal::Nanos next_release_ns() const noexcept;
  [[nodiscard]] std::size_t in_flight() const noexcept { return in_flight_; }
  [[nodiscard]] const LinkFaultStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const LinkFaultParams& params() const noexcept { return params_; }

 private:
  static constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
  struct Slot {
    hal::Nanos release_ns = 0;
    std::uint64_t order = 0;
    std::uint16_t size = 0;
    bool used = false;
    std::array<std::uint8_t, kMaxDatagram> bytes{};
  };
  struct Fate {
    bool lost = false;
    bool duplicate = false;
    bool corrupt = false;
    hal::Nanos delay_ns = 0;
  };
  [[nodiscard]] Fate decide(hal::Nanos now_ns) noexcept;
  void corrupt_bytes(std::span<std::uint8_t> bytes) noexcept;
  [[nodiscard]] bool in_outage(hal::Nanos t_ns) const noexcept;
  [[nodiscard]] std::size_t earliest() const noexcept;
  void enqueue(std::span<const std::uint8_t> datagram, hal::Nanos release_ns,
               bool corrupt) noexcept;

  LinkFaultParams params_;
  Random rng_;
  bool transparent_ = true;
  bool bad_state_ = false;
  hal::Nanos outage_from_ns_ = -1;
  hal::Nanos outage_to_ns_ = -1;
  std::uint64_t next_order_ = 0;
  std::size_t in_flight_ = 0;
  std::array<Slot, kCapacity> slots_{};
  LinkFaultStats stats_;
};

}  // namespace juggler::emu
