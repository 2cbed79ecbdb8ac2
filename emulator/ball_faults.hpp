#pragma once
// Seeded faults of the emulated ball tracker, applied to each observation before it is published:
// an outage, stuck values, outliers, a timestamp going backwards, a tracker restart.
//
// Pure and deterministic: the time of an observation is its own capture stamp (the emulator's
// plant time, ns from the start of the run), randomness from the seed. noexcept, no allocation.
#include <cstdint>

#include "emulator/random.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::emu {

/// Every knob defaults to "no fault". Times in s on the emulator's clock (0 = start of the run);
/// a negative start time turns that fault off.
struct BallFaultParams {
  /// No observation is published for captures in [outage_at_s, outage_at_s + outage_s).
  double outage_at_s = -1.0;
  double outage_s = 0.0;
  /// Captures in [stuck_at_s, stuck_at_s + stuck_s) all report the position of the first one in
  /// it (the tracker froze on a ghost); sequence numbers and stamps go on.
  double stuck_at_s = -1.0;
  double stuck_s = 0.0;
  /// Chance that an observation's position is moved `outlier_m` in a random direction.
  double outlier_probability = 0.0;
  double outlier_m = 0.3;
  /// The first capture at or after `backwards_at_s` is stamped `backwards_s` before the previous
  /// published one (a tracker clock stepping back).
  double backwards_at_s = -1.0;
  double backwards_s = 0.05;
  /// At `restart_at_s` the tracker restarts: sequence numbers start over from 1 and capture
  /// stamps from 0 (the tracker's clock restarts with it).
  double restart_at_s = -1.0;
};

/// Throws std::invalid_argument naming the first bad field.
void validate(const BallFaultParams& p);

struct BallFaultStats {
  std::uint64_t seen = 0;
  std::uint64_t suppressed_outage = 0;
  std::uint64_t stuck = 0;
  std::uint64_t outliers = 0;
  std::uint64_t backwards = 0;
  std::uint64_t restarts = 0;
};

/// The fields the emulator's summary reports (`fault_ball_*`), in its order, as `f(name, value)`;
/// `seen` is a diagnostic, not in it.
template <class F>
void for_each_field(const BallFaultStats& s, F&& f) {
  hal::named_fields<"suppressed_outage stuck outliers backwards restarts">(
      f, s.suppressed_outage, s.stuck, s.outliers, s.backwards, s.restarts);
}

class BallFaults {
 public:
  /// Throws std::invalid_argument for bad params.
  BallFaults(const BallFaultParams& params, std::uint64_t seed);

  /// Applies the faults due to `obs` (in place). Returns false when the observation must not be
  /// published (outage). Observations must come in capture order.
  [[nodiscard]] bool apply(hal::BallObservation& obs) noexcept;

  /// Plant time minus the tracker's own clock (its start, or its restart): a tracker sample's
  /// capture stamp plus this is plant time again.
  [[nodiscard]] hal::Nanos tracker_clock_offset_ns() const noexcept { return stamp_base_ns_; }
  [[nodiscard]] const BallFaultStats& stats() const noexcept { return stats_; }

 private:
  [[nodiscard]] static bool within(hal::Nanos t, hal::Nanos from, hal::Nanos length) noexcept {
    return from >= 0 && t >= from && t < from + length;
  }

  BallFaultParams params_;
  Random rng_;
  hal::Nanos outage_at_ns_, outage_ns_, stuck_at_ns_, stuck_ns_, backwards_at_ns_, backwards_ns_,
      restart_at_ns_;
  bool stuck_latched_ = false;
  hal::Vec3 stuck_position_{};
  bool backwards_done_ = false;
  bool restarted_ = false;
  std::uint32_t seq_base_ = 0;    // subtracted from the sequence after the restart
  hal::Nanos stamp_base_ns_ = 0;  // subtracted from the stamps after the restart
  bool have_last_ = false;
  hal::Nanos last_stamp_ns_ = 0;
  BallFaultStats stats_;
};

}  // namespace juggler::emu
