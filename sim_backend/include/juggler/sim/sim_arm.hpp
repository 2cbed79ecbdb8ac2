#pragma once
// The in-process arm of the `sim` deployment: the plant behind the HAL, in lock-step.
#include <cstdint>

#include "juggler/hal/interfaces.hpp"
#include "juggler/sim/plant.hpp"
#include "juggler/sim/sim_camera.hpp"
#include "juggler/sim/sim_clock.hpp"

namespace juggler::sim {

/// Counters of the arm's side of the protocol.
struct ArmStats {
  std::uint64_t states = 0;              ///< states handed out
  std::uint64_t commands = 0;            ///< commands accepted
  std::uint64_t rejected_seq = 0;        ///< commands whose reflected_seq was not the last state's
  std::uint64_t rejected_nonfinite = 0;  ///< commands with a NaN or infinite joint position
  std::uint64_t held = 0;                ///< periods stepped with no new command (previous held)
};

/// The fields the run summary reports (`sim_arm_*`), as `f(name, value)`; not for the loop.
template <class F>
void for_each_field(const ArmStats& c, F&& f) {
  hal::named_fields<"commands_rejected periods_held">(f, c.rejected_seq + c.rejected_nonfinite,
                                                      c.held);
}

class SimArm final : public hal::Arm {
 public:
  /// Drives `plant`, advances `clock` to the plant's time and lets `camera` (may be null) sample
  /// after every step. All three must outlive the arm. `end_ns` < 0: run until deactivated;
  /// otherwise the state at `end_ns` is the last one.
  SimArm(Plant& plant, SimClock& clock, SimCamera* camera, hal::Nanos end_ns = -1) noexcept;

  /// The first call returns the initial state at t = 0. Every later call applies the last
  /// accepted command (the previous one held if none came), advances the plant exactly one
  /// period, lets the camera sample and returns the new state: seq + 1, session
  /// kCommandingActive, quality kExcellent, safety kNormal, tau_measured_Nm = servo torque,
  /// tau_external_Nm = 0, q_commanded_rad = the command being tracked, q_commanded_prev_rad =
  /// the one tracked in the period before (the same when none came). Lock-step: the state is always
  /// on time, so `deadline` is not used. Returns kShutdown (out unchanged) after the end time or
  /// `deactivate`, kError if the plant failed (its fault then latched: `Plant::fault`). Loop
  /// thread only; allocates only inside a plant that does (Simbody), counted apart.
  [[nodiscard]] hal::Status await_state(hal::ArmState& out, hal::Nanos deadline) noexcept override;

  /// Takes the joint-position command for the next period. kRejected (and counted) when
  /// `reflected_seq` is not the last state's seq, before the first state, after shutdown, or when
  /// any position is not finite. Loop thread only; never blocks or allocates.
  [[nodiscard]] hal::Status send(const hal::ArmCommand& cmd) noexcept override;

  /// Plant period (ns).
  [[nodiscard]] hal::Nanos period() const noexcept override { return plant_.period_ns(); }

  /// Ends the run: later `await_state` calls return kShutdown.
  void deactivate() override { shutdown_ = true; }

  [[nodiscard]] const ArmStats& stats() const noexcept { return stats_; }

 private:
  void fill(hal::ArmState& out) const noexcept;

  Plant& plant_;
  SimClock& clock_;
  SimCamera* camera_;
  hal::Nanos end_ns_;
  bool started_ = false;
  bool shutdown_ = false;
  bool command_fresh_ = false;
  std::uint32_t seq_ = 0;
  core::Vec7 q_cmd_;
  core::Vec7 q_tracked_prev_;  // the command the plant tracked in the period before this one
  ArmStats stats_;
};

}  // namespace juggler::sim
