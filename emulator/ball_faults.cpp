#include "emulator/ball_faults.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace juggler::emu {
namespace {

void check(bool ok, const char* field, const char* expected) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": expected " + expected);
}

hal::Nanos at_ns(double s) { return s < 0.0 ? hal::Nanos{-1} : hal::to_nanos(s); }

}  // namespace

void validate(const BallFaultParams& p) {
  check(p.outage_s >= 0.0 && p.outage_s < 1e6, "outage_s", "a duration >= 0 s");
  check(p.stuck_s >= 0.0 && p.stuck_s < 1e6, "stuck_s", "a duration >= 0 s");
  check(p.outlier_probability >= 0.0 && p.outlier_probability <= 1.0, "outlier_probability",
        "a probability in [0, 1]");
  check(p.outlier_m >= 0.0 && p.outlier_m <= 100.0, "outlier_m", "a distance in [0, 100] m");
  check(p.backwards_s >= 0.0 && p.backwards_s <= 100.0, "backwards_s", "a time in [0, 100] s");
  for (double t : {p.outage_at_s, p.stuck_at_s, p.backwards_at_s, p.restart_at_s}) {
    check(t < 1e6, "*_at_s", "a time below 1e6 s (negative: off)");
  }
}

BallFaults::BallFaults(const BallFaultParams& params, std::uint64_t seed)
    : params_(params),
      rng_(seed),
      outage_at_ns_(at_ns(params.outage_at_s)),
      outage_ns_(hal::to_nanos(params.outage_s)),
      stuck_at_ns_(at_ns(params.stuck_at_s)),
      stuck_ns_(hal::to_nanos(params.stuck_s)),
      backwards_at_ns_(at_ns(params.backwards_at_s)),
      backwards_ns_(hal::to_nanos(params.backwards_s)),
      restart_at_ns_(at_ns(params.restart_at_s)) {
  validate(params);
}

bool BallFaults::apply(hal::BallObservation& obs) noexcept {
  ++stats_.seen;
  const hal::Nanos t = obs.capture_stamp_ns;
  // Draw the same numbers for every observation, so one knob does not reshuffle another.
  const bool outlier = rng_.chance(params_.outlier_probability);
  const Eigen::Vector3d direction =
      Eigen::Vector3d(rng_.gaussian(), rng_.gaussian(), rng_.gaussian()).normalized();

  if (!restarted_ && restart_at_ns_ >= 0 && t >= restart_at_ns_) {
    restarted_ = true;
    ++stats_.restarts;
    seq_base_ = obs.seq - 1;
    stamp_base_ns_ = t;
    have_last_ = false;
  }
  if (within(t, outage_at_ns_, outage_ns_)) {
    ++stats_.suppressed_outage;
    return false;
  }
  if (within(t, stuck_at_ns_, stuck_ns_)) {
    if (!stuck_latched_) {
      stuck_latched_ = true;
      stuck_position_ = obs.position_m;
    }
    obs.position_m = stuck_position_;
    ++stats_.stuck;
  } else if (outlier) {
    obs.position_m.map() += params_.outlier_m * direction;
    ++stats_.outliers;
  }
  obs.seq -= seq_base_;
  obs.capture_stamp_ns = t - stamp_base_ns_;
  if (!backwards_done_ && backwards_at_ns_ >= 0 && t >= backwards_at_ns_ && have_last_) {
    backwards_done_ = true;
    obs.capture_stamp_ns = last_stamp_ns_ - backwards_ns_;
    ++stats_.backwards;
  }
  have_last_ = true;
  last_stamp_ns_ = obs.capture_stamp_ns;
  return true;
}

}  // namespace juggler::emu
