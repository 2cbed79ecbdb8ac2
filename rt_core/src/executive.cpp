#include "juggler/core/executive.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "juggler/core/alloc_guard.hpp"

namespace juggler::core {
namespace {

constexpr double kHomingGain = 4.0;     // 1/s: the final exponential approach to the home pose
constexpr double kLandingSigmas = 2.0;  // a ball is reachable with this margin (its sigmas)
// A ball this much nearer the base axis than the paddle is met with the intercept posture.
constexpr double kInterceptInwardM = 0.1;

std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The speed override scales the limits the limiter plans with and the monitor checks against.
ExecutiveParams with_speed_override(ExecutiveParams p) noexcept {
  p.ik.velocity_scale *= p.mode.speed_override;
  p.ik.acceleration_scale *= p.mode.speed_override;
  return p;
}

}  // namespace

Executive::Executive(const RobotModel& model, const ExecutiveParams& params, hal::Arm& arm,
                     hal::BallSource& ball, const hal::Clock& clock,
                     hal::TelemetrySink* sink) noexcept
    : params_(with_speed_override(params)),
      period_s_(hal::to_seconds(arm.period())),
      model_(model),
      kinematics_(model_),
      ik_(model_, params_.ik),
      limiter_(model_, params_.ik),
      monitor_(model_, params_.ik, period_s_),
      estimator_(params.estimator),
      ball_model_{params.estimator.gravity_mps2, params.estimator.drag_per_m,
                  params.estimator.restitution, params.estimator.ball_radius_m},
      arm_(arm),
      ball_(ball),
      clock_(clock),
      sink_(sink) {
  reach_ = paddle_reach(model_);
  paddle_home_z_ = reach_.home_z_m;
}

void Executive::activate() noexcept {
  period_s_ = hal::to_seconds(arm_.period());
  monitor_ = CommandMonitor(model_, params_.ik, period_s_);
  estimator_.reset();
  held_ = BallEstimate{};
  tilt_lever_ = TiltLever{};
  supervisor_.reset(params_.mode.mode);
  q_start_.setConstant(std::numeric_limits<double>::quiet_NaN());
  operation_mode_ = hal::OperationMode::kUnknown;
  settled_s_ = 0.0;
  home_error_rad_ = std::numeric_limits<double>::infinity();
  goal_reached_ = false;
  have_command_ = false;
  q_cmd_.setZero();
  qd_cmd_.setZero();
  limited_cycles_ = 0;
  unreachable_balls_ = 0;
  unreachable_landing_m_ = 0.0;
  ball_refused_ = false;
  refused_ = false;
  refusal_counted_ = false;
  rim_cycles_ = 0;
  timeouts_ = 0;
  state_gaps_ = 0;
  silent_ns_ = 0;
  have_state_ = false;
  last_seq_ = 0;
  q_cmd_prev_.setZero();
  last_state_stamp_ = clock_.now();
}

bool Executive::plausible_robot_history(const Vec7& q1, const Vec7& q0) const noexcept {
  // The robot's own limits: its interpolator never leaves them nor moves faster than the joint
  // can (a small allowance for the rounding of a reported position).
  constexpr double kTolerance_rad = 1e-6;
  for (int i = 0; i < kJoints; ++i) {
    const Joint& j = model_.joints[static_cast<std::size_t>(i)];
    if (!(std::isfinite(q1[i]) && std::isfinite(q0[i]))) return false;
    if (q1[i] < j.q_min_rad - kTolerance_rad || q1[i] > j.q_max_rad + kTolerance_rad) return false;
    if (std::abs(q1[i] - q0[i]) > j.qd_max_rad_s * period_s_ + kTolerance_rad) return false;
  }
  return true;
}

Vec7 Executive::homing_velocity(const Vec7& target, double speed_scale) const noexcept {
  // A straight line in joint space: every joint arrives together, at a speed that respects the
  // homing fraction of the velocity limits and can still brake within the acceleration limits.
  const Vec7 e = target - q_cmd_;
  double gain = kHomingGain;
  for (int i = 0; i < kJoints; ++i) {
    const double ei = std::abs(e[i]);
    if (ei < 1e-12) continue;
    const double v = speed_scale * limiter_.velocity_limits()[i];
    const double a = 0.5 * limiter_.acceleration_limits()[i];
    gain = std::min({gain, v / ei, std::sqrt(2.0 * a / ei)});
  }
  return gain * e;
}

void Executive::check_run_mode(const hal::ArmState& state, Mode before, const Vec7& q) noexcept {
  const ModeParams& mp = params_.mode;
  const FaultSet& faults = supervisor_.faults();
  // The controller caps the speed in its test modes: a juggle there would only fault later.
  const bool test_mode = state.operation_mode == hal::OperationMode::kT1 ||
                         state.operation_mode == hal::OperationMode::kT2;
  if (mp.mode == RunMode::kJuggle && test_mode && !faults.has(Fault::kTestOperationMode)) {
    supervisor_.raise(Fault::kTestOperationMode);
  }
  if (mp.mode != RunMode::kHome) return;
  // Judged on every state before commanding begins, so the refusal comes before any motion.
  if (before == Mode::kConnecting && !faults.has(Fault::kHomeStartTooFar) &&
      ((q_start_ - model_.q_home_rad).cwiseAbs().array() > mp.home_max_start_distance_rad.array())
          .any()) {
    supervisor_.raise(Fault::kHomeStartTooFar);
  }
  home_error_rad_ = std::max((q - model_.q_home_rad).cwiseAbs().maxCoeff(),
                             (q_cmd_ - model_.q_home_rad).cwiseAbs().maxCoeff());
  if (before != Mode::kAtHome || faults.any()) {
    settled_s_ = 0.0;
    return;
  }
  settled_s_ = home_error_rad_ <= mp.home_tolerance_rad ? settled_s_ + period_s_ : 0.0;
  if (settled_s_ >= mp.home_settle_s) goal_reached_ = true;
}

bool Executive::ball_reachable(Mode before, const Vec3& paddle_p) noexcept {
  if (before != Mode::kWaitingForBall) return true;  // judged only on a ball about to be juggled
  const bool tracked = estimate_.health == EstimatorHealth::kTracking &&
                       estimate_.position_m.allFinite() && estimate_.velocity_mps.allFinite();
  const bool gone =
      estimate_.health == EstimatorHealth::kLost || estimate_.health == EstimatorHealth::kNoTrack;
  law::Landing land;
  if (tracked) {
    land = law::landing(estimate_.position_m, estimate_.velocity_mps,
                        paddle_p.z() + ball_model_.radius_m, ball_model_.gravity_mps2);
  }
  if (land.time_s > 0.0) {  // a ball above the paddle: judged on its predicted landing
    // Reachable only when the landing is within the rim's reach by twice its uncertainty: a
    // first estimate's velocity (a few frames) can move it by centimetres, so a ball near the
    // rim waits for a settled estimate.
    const double d = land.point_m.norm();
    const double sigma_m = estimate_.position_sigma_m + estimate_.velocity_sigma_mps * land.time_s;
    const bool refused = d + kLandingSigmas * sigma_m > reach_.rim_at(paddle_p.z());
    if (refused) unreachable_landing_m_ = d;
    if (refused && !refused_) refusal_counted_ = false;  // a new refusal
    refused_ = refused;
    return !refused_;
  }
  // At the paddle's height, or out of the tracker's view: a ball still refused is counted now,
  // once, on its last prediction (a first estimate's passing refusal is not).
  if ((tracked || gone) && refused_ && !refusal_counted_) {
    ++unreachable_balls_;
    refusal_counted_ = true;
    ball_refused_ = true;
  }
  const bool reachable = !refused_;
  if (gone) refused_ = false;  // the next ball is judged anew
  return reachable;
}

LimitedCommand Executive::brake() const noexcept {
  return limiter_.apply(q_cmd_, qd_cmd_, Vec7::Zero(), period_s_);
}

bool Executive::compute(const hal::ArmState& state,
                        std::span<const hal::BallObservation> observations,
                        hal::ArmCommand& command) noexcept {
  const double dt = period_s_;
  const SupervisorParams& sp = params_.supervisor;
  const bool commanding = state.session == hal::SessionState::kCommandingActive;
  const Vec7 q_robot = state.q_commanded_rad.map();  // the robot interpolator's own position
  Vec7 q = state.q_rad.map();
  const bool q_finite = q.allFinite();
  if (!q_finite) supervisor_.raise(Fault::kNonFiniteState);

  // Until a command has been sent, the robot's own commanded position is the reference: every
  // fallback brakes from there, so nothing is ever commanded far from where the robot is.
  const Mode before = supervisor_.mode();
  if (!have_command_ || before == Mode::kConnecting) {
    const Vec7 reference = q_robot.allFinite() ? q_robot : q;
    if (!reference.allFinite()) {
      supervisor_.raise(Fault::kNonFiniteState);
      return false;
    }
    q_cmd_ = reference;
    q_cmd_prev_ = reference;
    qd_cmd_.setZero();
    have_command_ = true;
    monitor_.reset(q_cmd_);
  } else if (commanding) {
    // What the robot did is the truth: when it did not apply the last commands as sent (it held
    // a period: a lost message, a late answer, a stall), the limiter's and the monitor's history
    // restart from the positions it reports as commanded in its last two periods (never the
    // measured ones, which lag by the tracking error), so no command jumps over a held period.
    const Vec7 q_robot_prev = state.q_commanded_prev_rad.map();
    if (!(q_robot == q_cmd_ && q_robot_prev == q_cmd_prev_)) {
      if (plausible_robot_history(q_robot, q_robot_prev)) {
        q_cmd_ = q_robot;
        q_cmd_prev_ = q_robot_prev;
        qd_cmd_ = (q_robot - q_robot_prev) / dt;
        monitor_.rebase(q_robot, q_robot_prev);
      } else {
        supervisor_.raise(Fault::kImplausibleState);  // kept our own history; HOLD brakes from it
      }
    }
  }
  if (!q_finite) q = q_cmd_;  // kinematics from the last command; the supervisor is holding
  operation_mode_ = state.operation_mode;
  if (before == Mode::kConnecting) q_start_ = q_cmd_;  // the robot's own position, this state's
  check_run_mode(state, before, q);

  const bool engaged = before == Mode::kHoming || before == Mode::kWaitingForBall ||
                       before == Mode::kJuggling || before == Mode::kBallLost ||
                       before == Mode::kStanding || before == Mode::kAtHome;
  if (state.safety != hal::SafetyState::kNormal) supervisor_.raise(Fault::kSafetyStop);
  if (engaged && !commanding) supervisor_.raise(Fault::kSessionLost);
  if (engaged && q_finite && (q - q_cmd_).cwiseAbs().maxCoeff() > sp.max_tracking_error_rad) {
    supervisor_.raise(Fault::kTrackingError);
  }

  PaddleKinematics pk;
  kinematics_.paddle(q, pk);
  const Vec3 paddle_p = pk.W_T_paddle.translation();
  const Vec3 paddle_n = pk.W_T_paddle.linear().col(2);
  const Vec3 paddle_v = pk.J.topRows<3>() * qd_cmd_;
  const PaddleState paddle{paddle_p, paddle_n, paddle_v, model_.paddle.radius_m,
                           0.5 * model_.paddle.thickness_m};
  estimator_.update(observations, paddle, state.stamp_ns, estimate_);
  const bool estimate_finite =
      estimate_.position_m.allFinite() && estimate_.velocity_mps.allFinite();
  if (!estimate_finite) supervisor_.raise(Fault::kNonFiniteEstimate);

  const Vec2 offset = estimate_.position_m.head<2>() - params_.law.center;
  const bool seen = estimate_finite && (estimate_.health == EstimatorHealth::kTracking ||
                                        estimate_.health == EstimatorHealth::kCoasting);
  SupervisorInputs in;
  in.commanding_active = commanding;
  const bool home_run = params_.mode.mode == RunMode::kHome;
  const double home_tolerance_rad =
      home_run ? std::min(sp.homing_tolerance_rad, params_.mode.home_tolerance_rad)
               : sp.homing_tolerance_rad;
  in.at_home = (model_.q_home_rad - q_cmd_).cwiseAbs().maxCoeff() < home_tolerance_rad;
  in.ball_tracked = estimate_finite && estimate_.health == EstimatorHealth::kTracking;
  in.ball_in_play = estimate_finite && estimate_.position_m.z() > paddle_p.z() &&
                    offset.norm() < sp.drop_radius_m;
  in.ball_dropped = seen && (estimate_.position_m.z() < paddle_home_z_ - sp.drop_height_m ||
                             offset.norm() > sp.drop_radius_m);
  in.ball_reachable = ball_reachable(before, paddle_p);
  in.at_rest = qd_cmd_.cwiseAbs().maxCoeff() < 1e-9;
  in.dt_s = dt;
  in.end_settle_s = sp.end_settle_s;
  const Mode mode = supervisor_.update(in, sp.hold_duration_s, sp.ball_lost_timeout_s);

  Vec7 qd_des = Vec7::Zero();
  PaddleTwist twist;
  switch (mode) {
    case Mode::kConnecting: break;
    case Mode::kHoming:
    case Mode::kWaitingForBall:
    case Mode::kBallLost:
    case Mode::kAtHome:
      // `home` moves at the speed override alone (it scales the limiter's limits already).
      qd_des = homing_velocity(model_.q_home_rad, home_run ? 1.0 : sp.homing_speed_scale);
      break;
    case Mode::kStanding:
      // Toward the start, where the command already is: zero, so the command stays the start's
      // position exactly.
      qd_des = homing_velocity(q_start_, sp.homing_speed_scale);
      break;
    case Mode::kJuggling: {
      const bool new_frame = estimate_.last_observation_stamp != held_.last_observation_stamp;
      if (!params_.law.input_hold || new_frame) held_ = estimate_;  // else: the frame's, held
      ball_refused_ = false;
      const LawInput law_in{held_.position_m, held_.velocity_mps, paddle_p,
                            paddle_n,         paddle_v,           paddle_home_z_,
                            reach_,           tilt_lever_,        dt};
      ball_model_.restitution = estimator_.restitution();  // the online estimate, or the prior
      ball_model_.drag_per_m = estimator_.drag_per_m();    // likewise
      ball_model_.radius_m = estimator_.ball_radius_m();   // likewise
      twist = paddle_twist(params_.law, law_in, ball_model_);
      tilt_lever_ = twist.tilt_lever;
      if (twist.rim_intercept) ++rim_cycles_;
      if (twist.task.allFinite()) {
        // A ball falling toward the base: the redundancy leans to the posture that reaches
        // there soonest (the model's intercept posture), not to home, whose branch drives A6
        // into its band on the way (docs/tuning.md).
        const bool inward =
            params_.ik.intercept_posture && model_.has_intercept_posture &&
            twist.intercept_weight > 0.0 &&
            held_.position_m.head<2>().norm() < paddle_p.head<2>().norm() - kInterceptInwardM;
        qd_des = inward ? ik_.solve(twist.task, pk.J, q, model_.q_intercept_rad,
                                    params_.ik.intercept_K_null)
                        : ik_.solve(twist.task, pk.J, q);
        // What the limiter will let each joint do this cycle, from the last command sent: its
        // velocity box and its acceleration window. A joint the solve drives outside hands its
        // share of the task to the others (`ik.saturation`).
        Vec7 lo, hi;
        limiter_.velocity_box(q_cmd_, dt, lo, hi);
        if (twist.intercept_weight > 0.0) {
          const Vec7 dmax =
              limiter_.acceleration_limits() * std::max(dt, params_.ik.saturation_horizon_s);
          hi = hi.cwiseMin(qd_cmd_ + dmax);
          lo = lo.cwiseMax(qd_cmd_ - dmax).cwiseMin(hi);
        }
        qd_des = ik_.saturate(qd_des, pk.J, lo, hi);
      }
      if (!twist.task.allFinite() || !qd_des.allFinite()) {
        supervisor_.raise(Fault::kNonFiniteCommand);  // brake this cycle; HOLD from the next
        qd_des.setZero();
      }
      break;
    }
    case Mode::kHold:
    case Mode::kStop: break;  // brake to rest within the limits, from the last command sent
  }

  LimitedCommand limited;
  if (mode == Mode::kConnecting) {
    limited = {q_cmd_, Vec7::Zero(), kLimitNone};  // answer with the robot's own position
  } else {
    limited = limiter_.apply(q_cmd_, qd_cmd_, qd_des, dt);
    if (!limited.q_rad.allFinite() || !limited.qd_rad_s.allFinite() ||
        (limited.flags & kLimitNonFinite) != 0) {
      supervisor_.raise(Fault::kNonFiniteCommand);
      limited = brake();
      if (!limited.q_rad.allFinite()) limited = {q_cmd_, Vec7::Zero(), kLimitNonFinite};
    }
    if ((limited.flags & kLimitOverrun) != 0) supervisor_.raise(Fault::kLimitOverrun);
  }
  if (!limiter_.inside_position_limits(limited.q_rad)) {
    supervisor_.raise(Fault::kCommandOutsideLimits);  // reported; never answered with a jump
  }
  if (limited.flags != kLimitNone) ++limited_cycles_;

  // The last stage: the monitor re-checks the stream the arm receives (while the session takes
  // commands) and replaces a bad command by its own braking step.
  Vec7 sent = limited.q_rad;
  if (commanding) {
    if (monitor_.check(limited.q_rad, sent) != kMonitorOk) {
      supervisor_.raise(Fault::kCommandStreamViolation);
    }
  } else {
    // Not in effect on the robot (it holds its own position): recorded, not checked, so that the
    // stream is judged across a re-entry into COMMANDING_ACTIVE with its real velocity.
    monitor_.record(sent);
  }
  qd_cmd_ = sent == limited.q_rad ? limited.qd_rad_s : Vec7((sent - q_cmd_) / dt);
  q_cmd_prev_ = q_cmd_;
  q_cmd_ = sent;

  command.reflected_seq = state.seq;
  command.q_rad.map() = q_cmd_;

  record_.stamp_ns = state.stamp_ns;
  record_.seq = state.seq;
  record_.mode = static_cast<std::uint8_t>(supervisor_.mode());
  record_.health = static_cast<std::uint8_t>(estimate_.health);
  record_.limit_flags = limited.flags;
  record_.operation_mode = static_cast<std::uint8_t>(state.operation_mode);
  record_.observations = static_cast<std::uint8_t>(std::min<std::size_t>(observations.size(), 255));
  record_.q_rad.map() = state.q_rad.map();
  record_.q_cmd_rad.map() = q_cmd_;
  record_.qd_cmd_rad_s.map() = qd_cmd_;
  record_.paddle_position_m.map() = paddle_p;
  record_.paddle_normal.map() = paddle_n;
  record_.ball_position_m.map() = estimate_.position_m;
  record_.ball_velocity_mps.map() = estimate_.velocity_mps;
  record_.observation_m.map().setConstant(std::nan(""));
  if (!observations.empty()) record_.observation_m = observations.back().position_m;
  record_.task.map() = twist.task;
  record_.l_effective = twist.l_effective;
  record_.impacts = estimator_.counters().impacts;
  record_.faults = supervisor_.faults().latched;
  record_.restitution = estimator_.restitution();
  record_.ball_radius_m = estimator_.ball_radius_m();
  return true;
}

CycleOutcome Executive::cycle() noexcept {
  alloc::Scope no_heap_from_here;  // the whole cycle is counted; must stay zero after activation
  const hal::Nanos period_ns = arm_.period();
  const hal::Nanos wait_ns = 2 * period_ns;
  const hal::Nanos waited_from = clock_.now();
  const hal::Status arrived = arm_.await_state(state_, waited_from + wait_ns);
  if (arrived == hal::Status::kShutdown) return CycleOutcome::kEnded;

  if (arrived != hal::Status::kOk) {
    ++timeouts_;
    if (arrived == hal::Status::kError) supervisor_.raise(Fault::kArmError);
    // The arm's silence is the time spent waiting for it, each wait counted up to its deadline:
    // a stall of this process (or of the whole machine) between two waits is not the arm's
    // silence, and the robot sends again as soon as it runs.
    silent_ns_ += std::min(clock_.now() - waited_from, wait_ns);
    if (hal::to_seconds(silent_ns_) > params_.supervisor.arm_timeout_s) {
      if (!supervisor_.faults().has(Fault::kArmTimeout)) supervisor_.raise(Fault::kArmTimeout);
      supervisor_.arm_lost();
    }
    return supervisor_.mode() == Mode::kStop ? CycleOutcome::kStopped : CycleOutcome::kRunning;
  }
  // Our own timing, every cycle: a stall of this process (or of the link) longer than the arm
  // timeout is seen here even though a state did arrive. The robot held meanwhile; the history
  // restarts from it in compute(), and the supervisor holds, braking.
  // The gap is the robot's periods since the last state (its sequence counter) as far as our own
  // clock saw them pass: a robot that went on while we stalled shows both; a stall of the whole
  // machine (the robot frozen with us) only ours, and the robot held through it anyway.
  const hal::Nanos arrived_ns = clock_.now();
  silent_ns_ = 0;
  if (have_state_) {
    const auto periods = static_cast<std::uint32_t>(state_.seq - last_seq_);
    const double gap_s = std::min(hal::to_seconds(arrived_ns - last_state_stamp_),
                                  static_cast<double>(periods) * period_s_);
    if (gap_s > params_.supervisor.max_state_gap_s) {
      ++state_gaps_;
      supervisor_.raise(Fault::kStateGap);
    }
  }
  have_state_ = true;
  last_seq_ = state_.seq;
  last_state_stamp_ = arrived_ns;

  int n = ball_.poll(observations_);
  if (n < 0) {
    supervisor_.raise(Fault::kBallSourceError);
    n = 0;
  }
  const std::int64_t t0 = steady_ns();
  hal::ArmCommand cmd;
  const bool have = compute(
      state_,
      std::span<const hal::BallObservation>(observations_.data(), static_cast<std::size_t>(n)),
      cmd);
  record_.compute_ns = steady_ns() - t0;
  // The loop's own timing from the state's arrival (measured, never decided on).
  const bool arrival_known = state_.receive_ns > 0;
  record_.wake_ns = arrival_known ? arrived_ns - state_.receive_ns : -1;
  record_.busy_ns = clock_.now() - arrived_ns;
  if (have && arm_.send(cmd) == hal::Status::kRejected) supervisor_.raise(Fault::kCommandRejected);
  record_.answer_ns = arrival_known ? clock_.now() - state_.receive_ns : -1;
  if (sink_ != nullptr && have) sink_->record(record_);
  return supervisor_.mode() == Mode::kStop ? CycleOutcome::kStopped : CycleOutcome::kRunning;
}

}  // namespace juggler::core
