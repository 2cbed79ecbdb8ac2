#include "juggler/core/executive.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "juggler/core/alloc_guard.hpp"

namespace juggler::core {
namespace {

constexpr double kHomingGain = 4.0;  // 1/s: the final exponential approach to the home pose

std::int64_t steady_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

Executive::Executive(const RobotModel& model, const ExecutiveParams& params, hal::Arm& arm,
                     hal::BallSource& ball, const hal::Clock& clock, hal::TelemetrySink* sink) noexcept
    : params_(params),
      model_(model),
      kinematics_(model_),
      ik_(model_, params.ik),
      limiter_(model_, params.ik),
      estimator_(params.estimator),
      ball_model_{params.estimator.gravity_mps2, params.estimator.drag_per_m,
                  params.estimator.restitution, params.estimator.ball_radius_m},
      arm_(arm),
      ball_(ball),
      clock_(clock),
      sink_(sink) {
  PaddleKinematics home;
  kinematics_.paddle(model_.q_home_rad, home);
  paddle_home_z_ = home.W_T_paddle.translation().z();
}

void Executive::activate() noexcept {
  estimator_.reset();
  supervisor_.reset();
  have_command_ = false;
  q_cmd_.setZero();
  qd_cmd_.setZero();
  limited_cycles_ = 0;
  timeouts_ = 0;
  last_state_stamp_ = clock_.now();
}

Vec7 Executive::homing_velocity() const noexcept {
  // A straight line in joint space: every joint arrives together, at a speed that respects the
  // homing fraction of the velocity limits and can still brake within the acceleration limits.
  const Vec7 e = model_.q_home_rad - q_cmd_;
  double gain = kHomingGain;
  for (int i = 0; i < kJoints; ++i) {
    const double ei = std::abs(e[i]);
    if (ei < 1e-12) continue;
    const double v = params_.supervisor.homing_speed_scale * limiter_.velocity_limits()[i];
    const double a = 0.5 * limiter_.acceleration_limits()[i];
    gain = std::min({gain, v / ei, std::sqrt(2.0 * a / ei)});
  }
  return gain * e;
}

hal::ArmCommand Executive::compute(const hal::ArmState& state,
                                   std::span<const hal::BallObservation> observations) noexcept {
  const double dt = params_.period_s;
  const SupervisorParams& sp = params_.supervisor;
  Vec7 q = state.q.map();
  if (!q.allFinite()) {
    supervisor_.raise(Fault::kNonFiniteState);
    q = have_command_ ? q_cmd_ : model_.q_home_rad;
  }
  if (!have_command_) {
    q_cmd_ = q;
    qd_cmd_.setZero();
    have_command_ = true;
  }
  const Mode before = supervisor_.mode();
  const bool commanding = state.session == hal::SessionState::kCommandingActive;
  const bool engaged = before == Mode::kHoming || before == Mode::kWaitingForBall ||
                       before == Mode::kJuggling || before == Mode::kBallLost;
  if (state.safety != hal::SafetyState::kNormal) supervisor_.raise(Fault::kSafetyStop);
  if (engaged && !commanding) supervisor_.raise(Fault::kSessionLost);
  if (engaged && (q - q_cmd_).cwiseAbs().maxCoeff() > sp.max_tracking_error_rad) {
    supervisor_.raise(Fault::kTrackingError);
  }

  PaddleKinematics pk;
  kinematics_.paddle(q, pk);
  const Vec3 paddle_p = pk.W_T_paddle.translation();
  const Vec3 paddle_n = pk.W_T_paddle.linear().col(2);
  const Vec3 paddle_v = pk.J.topRows<3>() * qd_cmd_;
  const PaddleState paddle{paddle_p, paddle_n, paddle_v, model_.paddle.radius_m,
                           0.5 * model_.paddle.thickness_m};
  estimator_.update(observations, paddle, state.stamp, estimate_);

  const Vec2 offset = estimate_.position_m.head<2>() - params_.law.center;
  const bool seen = estimate_.health == EstimatorHealth::kTracking ||
                    estimate_.health == EstimatorHealth::kCoasting;
  SupervisorInputs in;
  in.commanding_active = commanding;
  in.at_home = (model_.q_home_rad - q_cmd_).cwiseAbs().maxCoeff() < sp.homing_tolerance_rad;
  in.ball_tracked = estimate_.health == EstimatorHealth::kTracking;
  in.ball_in_play = estimate_.position_m.z() > paddle_p.z() && offset.norm() < sp.drop_radius_m;
  in.ball_dropped = seen && (estimate_.position_m.z() < paddle_home_z_ - sp.drop_height_m ||
                             offset.norm() > sp.drop_radius_m);
  in.at_rest = qd_cmd_.cwiseAbs().maxCoeff() < 1e-9;
  in.dt_s = dt;
  const Mode mode = supervisor_.update(in, sp.hold_duration_s, sp.ball_lost_timeout_s);

  Vec7 qd_des = Vec7::Zero();
  PaddleTwist twist;
  switch (mode) {
    case Mode::kConnecting:
      q_cmd_ = q;  // follow the robot until it takes commands
      qd_cmd_.setZero();
      break;
    case Mode::kHoming:
    case Mode::kWaitingForBall:
    case Mode::kBallLost:
      qd_des = homing_velocity();
      break;
    case Mode::kJuggling: {
      const LawInput law_in{estimate_.position_m, estimate_.velocity_mps, paddle_p, paddle_n,
                            paddle_v, paddle_home_z_};
      twist = paddle_twist(params_.law, law_in, ball_model_);
      qd_des = ik_.solve(twist.task, pk.J, q);
      break;
    }
    case Mode::kHold:
    case Mode::kStop:
      break;
  }

  LimitedCommand limited = mode == Mode::kConnecting
                               ? LimitedCommand{q_cmd_, Vec7::Zero(), kLimitNone}
                               : limiter_.apply(q_cmd_, qd_cmd_, qd_des, dt);
  // The last check before a command leaves: finite and inside every joint limit, always on.
  if (!limited.q_rad.allFinite() || !limited.qd_rad_s.allFinite()) {
    supervisor_.raise(Fault::kNonFiniteCommand);
    limited = {q_cmd_, Vec7::Zero(), kLimitNonFinite};
  }
  if (!limiter_.inside_position_limits(limited.q_rad)) {
    supervisor_.raise(Fault::kCommandOutsideLimits);
    limited.q_rad = q_cmd_;
    limited.qd_rad_s.setZero();
  }
  if (limited.flags != kLimitNone) ++limited_cycles_;
  q_cmd_ = limited.q_rad;
  qd_cmd_ = limited.qd_rad_s;

  hal::ArmCommand cmd;
  cmd.reflected_seq = state.seq;
  cmd.q.map() = q_cmd_;

  record_.stamp = state.stamp;
  record_.seq = state.seq;
  record_.mode = static_cast<std::uint8_t>(supervisor_.mode());
  record_.health = static_cast<std::uint8_t>(estimate_.health);
  record_.limit_flags = limited.flags;
  record_.observations = static_cast<std::uint8_t>(std::min<std::size_t>(observations.size(), 255));
  record_.q.map() = q;
  record_.q_cmd.map() = q_cmd_;
  record_.qd_cmd.map() = qd_cmd_;
  record_.paddle_position.map() = paddle_p;
  record_.paddle_normal.map() = paddle_n;
  record_.ball_position.map() = estimate_.position_m;
  record_.ball_velocity.map() = estimate_.velocity_mps;
  record_.observation.map().setConstant(std::nan(""));
  if (!observations.empty()) record_.observation = observations.back().position;
  record_.task.map() = twist.task;
  record_.l_effective = twist.l_effective;
  record_.impacts = estimator_.counters().impacts;
  record_.faults = supervisor_.faults().latched;
  return cmd;
}

CycleOutcome Executive::cycle() noexcept {
  const hal::Nanos period_ns = hal::to_nanos(params_.period_s);
  const hal::Status arrived = arm_.await_state(state_, clock_.now() + 2 * period_ns);
  if (arrived == hal::Status::kShutdown) return CycleOutcome::kEnded;
  alloc::Scope no_heap_from_here;  // counted; must stay zero after activation

  if (arrived != hal::Status::kOk) {
    ++timeouts_;
    if (arrived == hal::Status::kError) supervisor_.raise(Fault::kArmError);
    if (hal::to_seconds(clock_.now() - last_state_stamp_) > params_.supervisor.arm_timeout_s) {
      supervisor_.raise(Fault::kArmTimeout);
    }
    return supervisor_.mode() == Mode::kStop ? CycleOutcome::kStopped : CycleOutcome::kRunning;
  }
  last_state_stamp_ = clock_.now();

  int n = ball_.poll(observations_);
  if (n < 0) {
    supervisor_.raise(Fault::kBallSourceError);
    n = 0;
  }
  const std::int64_t t0 = steady_ns();
  const hal::ArmCommand cmd =
      compute(state_, std::span<const hal::BallObservation>(observations_.data(),
                                                            static_cast<std::size_t>(n)));
  record_.compute_ns = steady_ns() - t0;
  if (arm_.send(cmd) == hal::Status::kRejected) supervisor_.raise(Fault::kCommandRejected);
  if (sink_ != nullptr) sink_->record(record_);
  return supervisor_.mode() == Mode::kStop ? CycleOutcome::kStopped : CycleOutcome::kRunning;
}

}  // namespace juggler::core
