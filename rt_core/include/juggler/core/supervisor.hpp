#pragma once
// The supervisor: the core's mode machine and its latched, counted faults.
//
//   juggle: CONNECTING -> HOMING -> WAITING_FOR_BALL -> JUGGLING <-> BALL_LOST
//   hold:   CONNECTING -> STANDING (the position at the first commanding state, held)
//   home:   CONNECTING -> HOMING -> AT_HOME (held there; the run ends once settled)
//   any fault -> HOLD (decelerate to rest) -> STOP (frozen; only a restart leaves it)
//   an orderly end (request_end) -> HOLD without a fault -> STOP once at rest for a settle time
//   arm silent past its timeout -> STOP (nothing can be sent, so nothing to brake)
#include <array>
#include <cstddef>
#include <cstdint>

#include "juggler/core/params.hpp"

namespace juggler::core {

enum class Mode : std::uint8_t {
  kConnecting,
  kHoming,
  kWaitingForBall,
  kJuggling,
  kBallLost,
  kHold,
  kStop,
  // The bring-up modes (RunMode), after the others so that the juggle's numbers stay.
  kStanding,  ///< hold: commanding the robot's position at the first commanding state
  kAtHome,    ///< home: arrived, holding the home pose
};
inline constexpr std::size_t kModeKinds = static_cast<std::size_t>(Mode::kAtHome) + 1;
[[nodiscard]] const char* to_string(Mode m) noexcept;

enum class Fault : std::uint8_t {
  kArmTimeout,            ///< no state from the arm within its deadline
  kArmError,              ///< the arm backend reported a transport error
  kSessionLost,           ///< the robot left COMMANDING_ACTIVE while we were commanding
  kSafetyStop,            ///< the robot reported a safety or emergency stop
  kCommandRejected,       ///< the arm refused a command (e.g. a sequence mismatch)
  kNonFiniteState,        ///< the arm's state held a NaN or infinity
  kNonFiniteCommand,      ///< the law, IK or limiter produced a NaN or infinity (the arm brakes)
  kCommandOutsideLimits,  ///< a command outside a joint limit reached the last check
  kTrackingError,         ///< measured joints too far from the commanded ones
  kBallSourceError,       ///< the ball tracker reported a transport error
  kNonFiniteEstimate,     ///< the ball estimator produced a NaN or infinity
  kLimitOverrun,  ///< a joint could not brake for its position band in time (the margin gave)
  kCommandStreamViolation,  ///< the monitor caught a command outside a limit (and replaced it)
  /// Two states further apart than `supervisor.max_state_gap_s` (our own clock and the robot's
  /// periods): the loop or the link stalled while the robot held. The history restarts from the
  /// robot; HOLD.
  kStateGap,
  /// The robot reported a commanded position outside the joint limits or one that moved faster
  /// than the joint can: not adopted as the history; HOLD.
  kImplausibleState,
  /// `juggle` with the controller in T1 or T2 (it caps the speed there): refused; HOLD.
  kTestOperationMode,
  /// `home` from a start farther from home than `control.home_max_start_distance_rad` on some
  /// joint: refused before any motion; HOLD.
  kHomeStartTooFar,
  kCount,
};
inline constexpr std::size_t kFaultKinds = static_cast<std::size_t>(Fault::kCount);
[[nodiscard]] const char* to_string(Fault f) noexcept;

/// Faults latch (a bit per kind) and count every occurrence.
struct FaultSet {
  std::array<std::uint32_t, kFaultKinds> count{};
  std::uint32_t latched = 0;

  void raise(Fault f) noexcept {
    const auto i = static_cast<std::size_t>(f);
    ++count[i];
    latched |= 1u << i;
  }
  [[nodiscard]] bool any() const noexcept { return latched != 0; }
  [[nodiscard]] bool has(Fault f) const noexcept {
    return (latched >> static_cast<std::size_t>(f)) & 1u;
  }
  [[nodiscard]] std::uint32_t total() const noexcept {
    std::uint32_t n = 0;
    for (auto c : count) n += c;
    return n;
  }
};

/// What the supervisor looks at each cycle.
struct SupervisorInputs {
  bool commanding_active = false;  ///< the robot's session takes commands
  bool at_home = false;            ///< the command has settled at the home pose
  bool ball_tracked = false;       ///< the estimator has a fresh, healthy track
  bool ball_in_play = false;       ///< the ball is above the paddle and within reach
  bool ball_dropped = false;       ///< below the drop height or outside the drop radius
  /// The ball's predicted landing is within the paddle rim's reach: a ball that is not is never
  /// juggled at (WAITING_FOR_BALL waits on).
  bool ball_reachable = true;
  bool at_rest = false;  ///< the command's joint velocity is zero
  double dt_s = 0.0;
  double end_settle_s = 0.2;  ///< an orderly end holds at rest this long before STOP
};

class Supervisor {
 public:
  Supervisor() noexcept = default;

  /// Back to CONNECTING, no faults, for a run of `run_mode`.
  void reset(RunMode run_mode = RunMode::kJuggle) noexcept;
  /// Records a fault; the next `update` moves to HOLD. Any thread that owns the loop.
  void raise(Fault f) noexcept { faults_.raise(f); }
  /// The arm has been silent past its timeout: nothing can be sent, so nothing is left to brake
  /// (the robot holds by itself when commands stop). Goes straight to STOP.
  void arm_lost() noexcept { mode_ = Mode::kStop; }
  /// An orderly end of the run (its duration, SIGINT, SIGTERM): brake to rest in HOLD without a
  /// fault, hold `end_settle_s` at rest, then STOP. Idempotent.
  void request_end() noexcept { end_requested_ = true; }
  [[nodiscard]] bool end_requested() const noexcept { return end_requested_; }
  /// Advances the mode machine by one cycle and returns the mode to act in.
  Mode update(const SupervisorInputs& in, double hold_duration_s,
              double ball_lost_timeout_s) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] RunMode run_mode() const noexcept { return run_mode_; }
  [[nodiscard]] const FaultSet& faults() const noexcept { return faults_; }
  /// Times the ball has been lost in play.
  [[nodiscard]] std::uint32_t balls_lost() const noexcept { return balls_lost_; }

 private:
  Mode mode_ = Mode::kConnecting;
  RunMode run_mode_ = RunMode::kJuggle;
  FaultSet faults_;
  double in_hold_s_ = 0.0;
  double at_rest_s_ = 0.0;
  bool end_requested_ = false;
  double untracked_s_ = 0.0;
  std::uint32_t balls_lost_ = 0;
};

}  // namespace juggler::core
