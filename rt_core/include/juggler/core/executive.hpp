#pragma once
// The fixed-rate executive: one control cycle, paced by the arm.
//
//   await_state -> poll ball -> estimate -> law -> IK -> limits -> supervisor -> monitor -> send
//   -> record
//
// The period is the arm's (`Arm::period()`); nothing else holds a copy.
#include <array>
#include <limits>
#include <span>

#include "juggler/core/estimator.hpp"
#include "juggler/core/ik.hpp"
#include "juggler/core/kinematics.hpp"
#include "juggler/core/law.hpp"
#include "juggler/core/monitor.hpp"
#include "juggler/core/params.hpp"
#include "juggler/core/reach.hpp"
#include "juggler/core/supervisor.hpp"
#include "juggler/hal/interfaces.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::core {

struct ExecutiveParams {
  LawParams law;
  IkParams ik;
  EstimatorParams estimator;
  SupervisorParams supervisor;
  ModeParams mode;  ///< the run mode (`control.mode`): juggle, hold or home
};

enum class CycleOutcome : std::uint8_t {
  kRunning,  ///< go on
  kEnded,    ///< the arm backend has shut down (end of a simulation)
  kStopped,  ///< the supervisor reached STOP
};

class Executive {
 public:
  /// Start-up only. `sink` may be null. The references must outlive the executive.
  Executive(const RobotModel& model, const ExecutiveParams& params, hal::Arm& arm,
            hal::BallSource& ball, const hal::Clock& clock, hal::TelemetrySink* sink) noexcept;

  /// Resets estimator, supervisor and command history and reads the arm's period; the next
  /// cycle starts in CONNECTING.
  void activate() noexcept;

  /// Runs one cycle. Loop thread only; allocation-free; blocks only inside `Arm::await_state`.
  /// The whole cycle (await_state, poll, compute, send, record) runs inside an allocation-count
  /// scope (see alloc_guard.hpp); backends that allocate by design (the Simbody plant) exempt
  /// themselves and are counted apart.
  [[nodiscard]] CycleOutcome cycle() noexcept;

  /// The core step alone (estimator, law, IK, limits, supervisor, monitor) for one state and the
  /// observations that came with it. Also fills `last_record()`. Allocation-free. Returns false
  /// (and no command) only when no finite reference position exists at all: neither a command
  /// sent before nor the robot's commanded or measured position (the robot then holds by itself).
  [[nodiscard]] bool compute(const hal::ArmState& state,
                             std::span<const hal::BallObservation> observations,
                             hal::ArmCommand& command) noexcept;

  [[nodiscard]] Mode mode() const noexcept { return supervisor_.mode(); }
  [[nodiscard]] const FaultSet& faults() const noexcept { return supervisor_.faults(); }
  [[nodiscard]] const Supervisor& supervisor() const noexcept { return supervisor_; }
  [[nodiscard]] const BallEstimator& estimator() const noexcept { return estimator_; }
  [[nodiscard]] const BallEstimate& estimate() const noexcept { return estimate_; }
  /// The ball the law saw in the last JUGGLING cycle: `estimate()`, or with
  /// `LawParams::input_hold` the estimate of the cycle the last accepted frame arrived in.
  [[nodiscard]] const BallEstimate& law_ball() const noexcept { return held_; }
  [[nodiscard]] const hal::CycleRecord& last_record() const noexcept { return record_; }
  [[nodiscard]] const JointLimiter& limiter() const noexcept { return limiter_; }
  [[nodiscard]] const CommandMonitor& monitor() const noexcept { return monitor_; }
  /// Commands the monitor caught outside a limit (and replaced by its braking step).
  [[nodiscard]] std::uint64_t limit_violations() const noexcept {
    return monitor_.counters().violations;
  }
  [[nodiscard]] double period_s() const noexcept { return period_s_; }
  [[nodiscard]] const RobotModel& model() const noexcept { return model_; }
  /// Tests only: swaps in another limiter (e.g. a deliberately broken one) while the monitor keeps
  /// the configured limits.
  void replace_limiter_for_test(const JointLimiter& limiter) noexcept { limiter_ = limiter; }
  /// The paddle centre's height at the home pose (m).
  [[nodiscard]] double paddle_home_z() const noexcept { return paddle_home_z_; }
  /// The paddle's reach from the base axis, from the robot model at start-up.
  [[nodiscard]] const PaddleReach& reach() const noexcept { return reach_; }
  /// Balls refused as unreachable: while waiting for a ball, a tracked ball whose predicted
  /// landing point (at the paddle's height) lies beyond the paddle rim's reach (the arm stays at
  /// home; it juggles the ball once a landing is within reach), counted when such a ball falls
  /// to the paddle's height still refused.
  [[nodiscard]] std::uint64_t unreachable_balls() const noexcept { return unreachable_balls_; }
  /// The last refused ball's predicted landing distance from the base axis (m; 0 if none).
  [[nodiscard]] double unreachable_landing_m() const noexcept { return unreachable_landing_m_; }
  /// The last ball counted as unreachable was, and nothing was juggled since.
  [[nodiscard]] bool ball_refused() const noexcept { return ball_refused_; }
  /// Cycles of the juggle whose falling ball was met off-centre beyond the centre's reach.
  [[nodiscard]] std::uint64_t rim_intercept_cycles() const noexcept { return rim_cycles_; }
  /// Cycles whose command left a limit flag set (velocity, acceleration or position scaling).
  [[nodiscard]] std::uint64_t limited_cycles() const noexcept { return limited_cycles_; }
  [[nodiscard]] std::uint64_t timeouts() const noexcept { return timeouts_; }
  /// States further apart than the arm timeout (the `state_gap` fault).
  [[nodiscard]] std::uint64_t state_gaps() const noexcept { return state_gaps_; }
  /// Commanding cycles whose history was re-based on the robot's (it held a period).
  [[nodiscard]] std::uint64_t periods_rebased() const noexcept {
    return monitor_.counters().rebased;
  }

  [[nodiscard]] RunMode run_mode() const noexcept { return params_.mode.mode; }
  /// The run mode's parameters (the speed override as configured, before it scaled the limits).
  [[nodiscard]] const ModeParams& mode_params() const noexcept { return params_.mode; }
  /// The run mode's own end has come: `home` has stood at home, command and measured joints
  /// within `ModeParams::home_tolerance_rad`, for `home_settle_s` (never in `juggle` or
  /// `hold`). The caller then ends the run as at its duration (`request_end`).
  [[nodiscard]] bool goal_reached() const noexcept { return goal_reached_; }
  /// The robot's commanded position the run started from: while CONNECTING the newest state's
  /// (what a `home` start is judged on), then the one of the first commanding state (what
  /// `hold` commands). NaN before the first state.
  [[nodiscard]] const Vec7& start_q() const noexcept { return q_start_; }
  /// The operation mode the newest state reported (T1, T2, AUT; unknown before a state).
  [[nodiscard]] hal::OperationMode operation_mode() const noexcept { return operation_mode_; }
  /// The largest |q_measured - home| and |q_command - home| over the joints in the last cycle
  /// (rad): how far `home` still is.
  [[nodiscard]] double home_error_rad() const noexcept { return home_error_rad_; }

  /// An orderly end (the run's duration, SIGINT, SIGTERM): the supervisor brakes to rest in HOLD
  /// without a fault, holds the settle time, then STOP; `cycle()` returns kStopped then.
  void request_end() noexcept { supervisor_.request_end(); }

 private:
  /// A straight line in joint space to `target`, at `speed_scale` of the limiter's velocity
  /// limits, braking within its acceleration limits.
  Vec7 homing_velocity(const Vec7& target, double speed_scale) const noexcept;
  /// The run mode's checks on a state: a refusal (a fault) and the end of `home`.
  void check_run_mode(const hal::ArmState& state, Mode before, const Vec7& q) noexcept;
  [[nodiscard]] bool plausible_robot_history(const Vec7& q1, const Vec7& q0) const noexcept;
  LimitedCommand brake() const noexcept;
  /// While waiting for a ball: false for a tracked ball predicted to land beyond the paddle
  /// rim's reach (counted, the landing distance kept); true otherwise.
  [[nodiscard]] bool ball_reachable(Mode before, const Vec3& paddle_p) noexcept;

  ExecutiveParams params_;
  double period_s_;
  RobotModel model_;
  Kinematics kinematics_;
  DifferentialIk ik_;
  JointLimiter limiter_;
  CommandMonitor monitor_;
  BallEstimator estimator_;
  Supervisor supervisor_;
  BallModel ball_model_;
  hal::Arm& arm_;
  hal::BallSource& ball_;
  const hal::Clock& clock_;
  hal::TelemetrySink* sink_;

  std::array<hal::BallObservation, 64> observations_{};
  hal::ArmState state_{};
  Vec7 q_cmd_ = Vec7::Zero();        // the last command sent
  Vec7 q_cmd_prev_ = Vec7::Zero();   // the command before it (the robot's history when re-based)
  Vec7 qd_cmd_ = Vec7::Zero();       // its velocity, (q[k] - q[k-1]) / T
  bool have_command_ = false;        // q_cmd_ holds a command (or the robot's position at rest)
  hal::Nanos last_state_stamp_ = 0;  // HAL-clock time the last state arrived
  std::uint32_t last_seq_ = 0;
  bool have_state_ = false;
  std::uint64_t state_gaps_ = 0;
  hal::Nanos silent_ns_ = 0;  // time waited for the arm in vain since its last state
  BallEstimate estimate_{};
  BallEstimate
      held_{};  // what the law sees (`LawParams::input_hold`: the estimate at the last frame)
  hal::CycleRecord record_{};
  double paddle_home_z_ = 0.0;
  PaddleReach reach_{};
  std::uint64_t unreachable_balls_ = 0;
  double unreachable_landing_m_ = 0.0;
  bool ball_refused_ = false;
  bool refused_ = false;          // the ball now judged is refused
  bool refusal_counted_ = false;  // ... and was counted (it reached the paddle's height)
  std::uint64_t rim_cycles_ = 0;
  TiltLever tilt_lever_{};  // the tilt lever's planned offset (`LawParams::tilt_lever`)
  std::uint64_t limited_cycles_ = 0;
  std::uint64_t timeouts_ = 0;
  Vec7 q_start_ = Vec7::Constant(std::numeric_limits<double>::quiet_NaN());
  hal::OperationMode operation_mode_ = hal::OperationMode::kUnknown;
  double settled_s_ = 0.0;  // `home`: time at home within the tolerance
  double home_error_rad_ = std::numeric_limits<double>::infinity();
  bool goal_reached_ = false;
};

}  // namespace juggler::core
