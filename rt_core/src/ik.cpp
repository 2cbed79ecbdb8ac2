#include "juggler/core/ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace juggler::core {
namespace {

using Mat5 = Eigen::Matrix<double, 5, 5>;
using Jacobian5 = Eigen::Matrix<double, 5, kJoints>;

Jacobian5 task_jacobian(const Jacobian& J) noexcept {
  Jacobian5 J5;
  J5.topRows<4>() = J.topRows<4>();  // v_x v_y v_z w_x
  J5.row(4) = J.row(4);              // w_y; w_z (row 5) is free
  return J5;
}

// An empty intersection by less than this fraction of one step's velocity change is rounding.
constexpr double kOverrunTolerance = 1e-9;

}  // namespace

DifferentialIk::DifferentialIk(const RobotModel& model, const IkParams& params) noexcept
    : params_(params), q_home_(model.q_home_rad) {}

template <typename Mat>
double DifferentialIk::damping_squared(const Mat& JJt) const noexcept {
  // Damping grows smoothly as the task Jacobian loses rank (Nakamura & Hanafusa's rule).
  const double w = std::sqrt(std::max(JJt.determinant(), 0.0));
  double lambda2 = params_.damping * params_.damping;
  if (w < params_.manipulability_min) {
    const double ratio = w / params_.manipulability_min;
    lambda2 += (1.0 - ratio * ratio) * params_.damping_max * params_.damping_max;
  }
  return lambda2;
}

double DifferentialIk::manipulability(const Jacobian& J) noexcept {
  const Jacobian5 J5 = task_jacobian(J);
  return std::sqrt(std::max((J5 * J5.transpose()).determinant(), 0.0));
}

Vec7 DifferentialIk::solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad) const noexcept {
  return solve(task, J, q_rad, q_home_, params_.K_null);
}

Vec7 DifferentialIk::solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad,
                           const Vec7& q_target, double K_null) const noexcept {
  const Jacobian5 J5 = task_jacobian(J);
  const Mat5 JJt = J5 * J5.transpose();
  if (params_.mode == IkMode::kPseudoInverse) {
    const Eigen::PartialPivLU<Mat5> lu(JJt);
    if (!(std::abs(lu.determinant()) > 0.0)) return Vec7::Constant(std::nan(""));
    return J5.transpose() * lu.solve(task);
  }
  const Eigen::LDLT<Mat5> solver(JJt + damping_squared(JJt) * Mat5::Identity());
  Vec7 qd_task = J5.transpose() * solver.solve(task);
  if (params_.stroke_direction.any()) {
    // The vertical part along the synergy: its own task part removed, so what is added stays in
    // the (damped) nullspace and the task is met as before.
    const Vec7 along = params_.stroke_direction * task[2];
    qd_task += along - J5.transpose() * solver.solve(J5 * along);
  }
  const Vec7 qd_posture = K_null * (q_target - q_rad);
  const Vec7 qd_null = qd_posture - J5.transpose() * solver.solve(J5 * qd_posture);
  return qd_task + qd_null;
}

Vec7 DifferentialIk::saturate(const Vec7& qd, const Jacobian& J, const Vec7& lo,
                              const Vec7& hi) const noexcept {
  if (params_.mode != IkMode::kDamped || !params_.saturation || !qd.allFinite()) return qd;
  const Jacobian5 J5 = task_jacobian(J);
  Vec7 held = qd;            // qd with the held joints at their edge
  Vec7 free = Vec7::Ones();  // 1: the joint may still move, 0: held
  Vec7 out = qd;
  for (int pass = 0; pass < kJoints; ++pass) {
    int worst = -1;
    double excess = 0.0;
    for (int i = 0; i < kJoints; ++i) {
      if (free[i] == 0.0) continue;
      const double e = std::max(out[i] - hi[i], lo[i] - out[i]);
      if (e > excess) {
        excess = e;
        worst = i;
      }
    }
    if (worst < 0) break;  // inside the box
    held[worst] = std::clamp(out[worst], lo[worst], hi[worst]);
    free[worst] = 0.0;
    // The held joints' lost share of the task, from the solve's own qd (not the last pass's): the
    // correction is the damped minimum-norm one over the joints still free.
    const Jacobian5 JF = J5 * free.asDiagonal();
    const Mat5 JJt = JF * JF.transpose();
    const Eigen::LDLT<Mat5> solver(JJt + damping_squared(JJt) * Mat5::Identity());
    out = held + JF.transpose() * solver.solve(J5 * (qd - held));
  }
  return out.allFinite() ? out : qd;
}

JointLimiter::JointLimiter(const RobotModel& model, const IkParams& params) noexcept {
  for (int i = 0; i < kJoints; ++i) {
    const Joint& j = model.joints[static_cast<std::size_t>(i)];
    q_min_[i] = j.q_min_rad;
    q_max_[i] = j.q_max_rad;
    q_lo_[i] = j.q_min_rad + params.position_margin_rad;
    q_hi_[i] = j.q_max_rad - params.position_margin_rad;
    qd_max_[i] = j.qd_max_rad_s * params.velocity_scale;
    qdd_max_[i] = j.qdd_max_rad_s2 * params.acceleration_scale;
  }
}

bool JointLimiter::inside_position_limits(const Vec7& q_rad) const noexcept {
  return (q_rad.array() >= q_min_.array()).all() && (q_rad.array() <= q_max_.array()).all();
}

void JointLimiter::velocity_box(const Vec7& q_prev, double dt_s, Vec7& lo,
                                Vec7& hi) const noexcept {
  for (int i = 0; i < kJoints; ++i) {
    hi[i] = std::min(qd_max_[i], braking_speed(q_hi_[i] - q_prev[i], qdd_max_[i], dt_s));
    lo[i] = -std::min(qd_max_[i], braking_speed(q_prev[i] - q_lo_[i], qdd_max_[i], dt_s));
  }
}

double JointLimiter::braking_speed(double room, double qdd_max, double dt_s) noexcept {
  // Moving at v this step and then braking by d = qdd_max T per step covers
  //   f(v) = T * sum_{j=0..n} (v - j d) = T ((n+1) v - d n (n+1) / 2),  n = floor(v / d),
  // which is increasing in v; at v = n d it is T d n (n+1) / 2. Invert it piece by piece.
  if (!(room > 0.0)) return 0.0;
  const double d = qdd_max * dt_s;
  const double unit = dt_s * d;  // f(n d) = unit * n (n+1) / 2
  double n = std::floor((std::sqrt(1.0 + 8.0 * room / unit) - 1.0) / 2.0);
  if (n > 0.0 && unit * n * (n + 1.0) / 2.0 > room) n -= 1.0;  // rounding, either way
  if (unit * (n + 1.0) * (n + 2.0) / 2.0 <= room) n += 1.0;
  const double v = room / (dt_s * (n + 1.0)) + d * n / 2.0;
  return v * (1.0 - 1e-12);  // stay a hair inside: the monitor re-checks with its own arithmetic
}

LimitedCommand JointLimiter::apply(const Vec7& q_prev, const Vec7& qd_prev, const Vec7& qd_des_in,
                                   double dt_s) const noexcept {
  LimitedCommand out;
  Vec7 qd_des = qd_des_in;
  if (!qd_des.allFinite()) {
    qd_des.setZero();
    out.flags |= kLimitNonFinite;
  }

  // Per joint: the velocity box and the acceleration window around the last velocity.
  Vec7 lo, hi, acc_lo, acc_hi;
  velocity_box(q_prev, dt_s, lo, hi);
  for (int i = 0; i < kJoints; ++i) {
    const double dmax = qdd_max_[i] * dt_s;
    acc_lo[i] = qd_prev[i] - dmax;
    acc_hi[i] = qd_prev[i] + dmax;
  }

  // Velocity: scale the whole vector into the box [lo, hi] (the box always holds 0).
  double scale = 1.0;
  for (int i = 0; i < kJoints; ++i) {
    if (qd_des[i] > hi[i]) scale = std::min(scale, hi[i] / qd_des[i]);
    if (qd_des[i] < lo[i]) scale = std::min(scale, lo[i] / qd_des[i]);
  }
  if (scale < 1.0) {
    qd_des *= std::max(scale, 0.0);
    out.flags |= kLimitVelocity;
  }

  // Acceleration: move from the last velocity toward the target along the straight line.
  const Vec7 delta = qd_des - qd_prev;
  double step = 1.0;
  for (int i = 0; i < kJoints; ++i) {
    const double dmax = qdd_max_[i] * dt_s;
    if (std::abs(delta[i]) > dmax) step = std::min(step, dmax / std::abs(delta[i]));
  }
  if (step < 1.0) out.flags |= kLimitAcceleration;
  Vec7 qd = qd_prev + step * delta;

  // The box shrinks as a joint nears a bound, so the line may leave it: clamp that joint into the
  // box and the acceleration window together. The invariant keeps their intersection non-empty;
  // where it is empty, the acceleration limit wins and the margin gives.
  for (int i = 0; i < kJoints; ++i) {
    const double a = std::max(lo[i], acc_lo[i]);
    const double b = std::min(hi[i], acc_hi[i]);
    if (a <= b + kOverrunTolerance * qdd_max_[i] * dt_s) {  // rounding is not an overrun
      if (a > b) {
        qd[i] = acc_lo[i] > hi[i] ? acc_lo[i] : acc_hi[i];
        out.flags |= kLimitPosition;
      } else if (qd[i] > b || qd[i] < a) {
        qd[i] = std::clamp(qd[i], a, b);
        out.flags |= kLimitPosition;
      }
    } else {
      qd[i] = acc_lo[i] > hi[i] ? acc_lo[i] : acc_hi[i];  // brake as hard as allowed
      out.flags |= kLimitOverrun;
    }
  }
  if (!qd.allFinite()) {  // only from a non-finite q_prev or qd_prev: nothing safe to derive
    qd.setZero();
    out.flags |= kLimitNonFinite;
  }
  out.qd_rad_s = qd;
  out.q_rad = q_prev + qd * dt_s;
  return out;
}

}  // namespace juggler::core
