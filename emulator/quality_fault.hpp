#pragma once
// The injected quality fault of the FRI link (`faults.fri.fair_at_s`, `faults.fri.fair_s`): for a
// window of the run the robot reports quality FAIR (at most: a POOR link stays POOR). Whether the
// robot keeps commanding at FAIR is FriServerParams::command_at_fair
// (`faults.fri.command_at_fair`). Pure: time comes in as an argument.
#include "juggler/hal/types.hpp"

namespace juggler::emu {

struct QualityFaultParams {
  double fair_at_s = -1.0;  ///< seconds into the run the window begins; < 0: no window
  double fair_s = 0.0;      ///< its length (s)
};

/// True when `run_ns` (nanoseconds into the run) lies in [fair_at_s, fair_at_s + fair_s).
[[nodiscard]] inline bool in_fair_window(const QualityFaultParams& p, hal::Nanos run_ns) noexcept {
  if (!(p.fair_at_s >= 0.0 && p.fair_s > 0.0)) return false;
  const hal::Nanos from = hal::to_nanos(p.fair_at_s);
  return run_ns >= from && run_ns < from + hal::to_nanos(p.fair_s);
}

}  // namespace juggler::emu
