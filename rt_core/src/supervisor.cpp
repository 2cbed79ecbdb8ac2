#include "juggler/core/supervisor.hpp"

namespace juggler::core {

const char* to_string(Mode m) noexcept {
  switch (m) {
    case Mode::kConnecting: return "CONNECTING";
    case Mode::kHoming: return "HOMING";
    case Mode::kWaitingForBall: return "WAITING_FOR_BALL";
    case Mode::kJuggling: return "JUGGLING";
    case Mode::kBallLost: return "BALL_LOST";
    case Mode::kHold: return "HOLD";
    case Mode::kStop: return "STOP";
    case Mode::kStanding: return "STANDING";
    case Mode::kAtHome: return "AT_HOME";
  }
  return "?";
}

const char* to_string(Fault f) noexcept {
  switch (f) {
    case Fault::kArmTimeout: return "arm_timeout";
    case Fault::kArmError: return "arm_error";
    case Fault::kSessionLost: return "session_lost";
    case Fault::kSafetyStop: return "safety_stop";
    case Fault::kCommandRejected: return "command_rejected";
    case Fault::kNonFiniteState: return "non_finite_state";
    case Fault::kNonFiniteCommand: return "non_finite_command";
    case Fault::kCommandOutsideLimits: return "command_outside_limits";
    case Fault::kTrackingError: return "tracking_error";
    case Fault::kBallSourceError: return "ball_source_error";
    case Fault::kNonFiniteEstimate: return "non_finite_estimate";
    case Fault::kLimitOverrun: return "limit_overrun";
    case Fault::kCommandStreamViolation: return "command_stream_violation";
    case Fault::kStateGap: return "state_gap";
    case Fault::kImplausibleState: return "implausible_state";
    case Fault::kTestOperationMode: return "test_operation_mode";
    case Fault::kHomeStartTooFar: return "home_start_too_far";
    case Fault::kCount: break;
  }
  return "?";
}

void Supervisor::reset(RunMode run_mode) noexcept {
  *this = Supervisor{};
  run_mode_ = run_mode;
}

Mode Supervisor::update(const SupervisorInputs& in, double hold_duration_s,
                        double ball_lost_timeout_s) noexcept {
  if ((faults_.any() || end_requested_) && mode_ != Mode::kHold && mode_ != Mode::kStop) {
    mode_ = Mode::kHold;
    in_hold_s_ = 0.0;
    at_rest_s_ = 0.0;
  }
  switch (mode_) {
    case Mode::kConnecting:
      if (in.commanding_active) {
        mode_ = run_mode_ == RunMode::kHold ? Mode::kStanding : Mode::kHoming;
      }
      break;
    case Mode::kHoming:
      if (in.at_home) mode_ = run_mode_ == RunMode::kHome ? Mode::kAtHome : Mode::kWaitingForBall;
      break;
    case Mode::kStanding:
    case Mode::kAtHome: break;  // until the run ends (request_end) or a fault
    case Mode::kWaitingForBall:
      if (in.ball_tracked && in.ball_in_play && !in.ball_dropped && in.ball_reachable) {
        mode_ = Mode::kJuggling;
        untracked_s_ = 0.0;
      }
      break;
    case Mode::kJuggling:
      untracked_s_ = in.ball_tracked ? 0.0 : untracked_s_ + in.dt_s;
      if (in.ball_dropped || untracked_s_ > ball_lost_timeout_s) {
        mode_ = Mode::kBallLost;
        ++balls_lost_;
      }
      break;
    case Mode::kBallLost:
      if (in.at_home) mode_ = Mode::kWaitingForBall;
      break;
    case Mode::kHold:
      in_hold_s_ += in.dt_s;
      at_rest_s_ = in.at_rest ? at_rest_s_ + in.dt_s : 0.0;
      if (in.at_rest && in_hold_s_ >= hold_duration_s) mode_ = Mode::kStop;
      // An orderly end stops once it has held at rest for the settle time (before a fault's
      // hold duration is up if braking was quick).
      if (end_requested_ && !faults_.any() && at_rest_s_ >= in.end_settle_s) mode_ = Mode::kStop;
      break;
    case Mode::kStop: break;
  }
  return mode_;
}

}  // namespace juggler::core
