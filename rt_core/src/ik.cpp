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

}  // namespace

DifferentialIk::DifferentialIk(const RobotModel& model, const IkParams& params) noexcept
    : params_(params), q_home_(model.q_home_rad) {}

double DifferentialIk::manipulability(const Jacobian& J) noexcept {
  const Jacobian5 J5 = task_jacobian(J);
  return std::sqrt(std::max((J5 * J5.transpose()).determinant(), 0.0));
}

Vec7 DifferentialIk::solve(const Vec5& task, const Jacobian& J, const Vec7& q_rad) const noexcept {
  const Jacobian5 J5 = task_jacobian(J);
  const Mat5 JJt = J5 * J5.transpose();
  // Damping grows smoothly as the task Jacobian loses rank (Nakamura & Hanafusa's rule).
  const double w = std::sqrt(std::max(JJt.determinant(), 0.0));
  double lambda2 = params_.damping * params_.damping;
  if (w < params_.manipulability_min) {
    const double ratio = w / params_.manipulability_min;
    lambda2 += (1.0 - ratio * ratio) * params_.damping_max * params_.damping_max;
  }
  const Eigen::LDLT<Mat5> solver(JJt + lambda2 * Mat5::Identity());
  const Vec7 qd_task = J5.transpose() * solver.solve(task);
  const Vec7 qd_posture = params_.K_null * (q_home_ - q_rad);
  const Vec7 qd_null = qd_posture - J5.transpose() * solver.solve(J5 * qd_posture);
  return qd_task + qd_null;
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

LimitedCommand JointLimiter::apply(const Vec7& q_prev, const Vec7& qd_prev, const Vec7& qd_des_in,
                                   double dt_s) const noexcept {
  LimitedCommand out;
  Vec7 qd_des = qd_des_in;
  if (!qd_des.allFinite()) {
    qd_des.setZero();
    out.flags |= kLimitNonFinite;
  }

  // Per-joint bounds from the position limits: never cross the margin within a step, and never
  // move so fast toward it that the acceleration limit could not stop the joint in time.
  Vec7 lo, hi;
  for (int i = 0; i < kJoints; ++i) {
    const double room_hi = std::max(q_hi_[i] - q_prev[i], 0.0);
    const double room_lo = std::max(q_prev[i] - q_lo_[i], 0.0);
    hi[i] = std::min({qd_max_[i], room_hi / dt_s, std::sqrt(2.0 * qdd_max_[i] * room_hi)});
    lo[i] = -std::min({qd_max_[i], room_lo / dt_s, std::sqrt(2.0 * qdd_max_[i] * room_lo)});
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

  // Acceleration: move from the last velocity toward the target along the straight line; the box
  // is convex, so the result stays inside it when the last velocity was.
  const Vec7 delta = qd_des - qd_prev;
  double step = 1.0;
  for (int i = 0; i < kJoints; ++i) {
    const double dmax = qdd_max_[i] * dt_s;
    if (std::abs(delta[i]) > dmax) step = std::min(step, dmax / std::abs(delta[i]));
  }
  if (step < 1.0) out.flags |= kLimitAcceleration;
  Vec7 qd = qd_prev + step * delta;

  // The box moves with q; position safety wins over the acceleration limit.
  for (int i = 0; i < kJoints; ++i) {
    if (qd[i] > hi[i] || qd[i] < lo[i]) {
      qd[i] = std::clamp(qd[i], lo[i], hi[i]);
      out.flags |= kLimitPosition;
    }
  }
  if (!qd.allFinite()) {
    qd.setZero();
    out.flags |= kLimitNonFinite;
  }
  out.qd_rad_s = qd;
  out.q_rad = (q_prev + qd * dt_s).cwiseMax(q_lo_.cwiseMin(q_prev)).cwiseMin(q_hi_.cwiseMax(q_prev));
  out.q_rad = out.q_rad.cwiseMax(q_min_).cwiseMin(q_max_);
  return out;
}

}  // namespace juggler::core
