#include "juggler/core/monitor.hpp"

#include <cmath>

namespace juggler::core {
namespace {

// Rounding allowances: positions near 3 rad carry about 5e-16 rad of error, so a second difference
// over T^2 (T >= 0.1 ms) carries under 3e-7 rad/s^2. The allowances are far below any limit.
constexpr double kRelative = 1e-9;
constexpr double kPosition_rad = 1e-9;
constexpr double kVelocity_rad_s = 1e-9;
constexpr double kAcceleration_rad_s2 = 1e-6;

}  // namespace

CommandMonitor::CommandMonitor(const RobotModel& model, const IkParams& params,
                               double period_s) noexcept
    : period_s_(period_s) {
  for (std::size_t i = 0; i < static_cast<std::size_t>(kJoints); ++i) {
    const Joint& j = model.joints[i];
    lo_[i] = j.q_min_rad + params.position_margin_rad;
    hi_[i] = j.q_max_rad - params.position_margin_rad;
    qd_max_[i] = j.qd_max_rad_s * params.velocity_scale;
    qdd_max_[i] = j.qdd_max_rad_s2 * params.acceleration_scale;
  }
}

void CommandMonitor::reset(const Vec7& q_robot_rad) noexcept {
  q1_ = q_robot_rad;
  q2_ = q_robot_rad;
  primed_ = true;
  ++counters_.resets;
}

std::uint8_t CommandMonitor::violations_of(const Vec7& q) const noexcept {
  std::uint8_t bad = kMonitorOk;
  const double T = period_s_;
  for (int k = 0; k < kJoints; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (!std::isfinite(q[k])) {
      bad |= kMonitorNonFinite;
      continue;
    }
    const double over = std::max(q[k] - hi_[i], lo_[i] - q[k]);
    const double over_before = std::max(q1_[k] - hi_[i], lo_[i] - q1_[k]);
    if (over > kPosition_rad && over > over_before + kPosition_rad) bad |= kMonitorPosition;
    const double v = (q[k] - q1_[k]) / T;
    if (std::abs(v) > qd_max_[i] * (1.0 + kRelative) + kVelocity_rad_s) bad |= kMonitorVelocity;
    const double a = (q[k] - 2.0 * q1_[k] + q2_[k]) / (T * T);
    if (std::abs(a) > qdd_max_[i] * (1.0 + kRelative) + kAcceleration_rad_s2) {
      bad |= kMonitorAcceleration;
    }
  }
  return bad;
}

std::uint8_t CommandMonitor::check(const Vec7& q_rad, Vec7& sent) noexcept {
  ++counters_.checked;
  if (!primed_) {
    // A caller that skipped `reset`: there is no history to check against. Counted, never silent;
    // the history starts here.
    ++counters_.violations;
    ++counters_.non_finite;
    if (q_rad.allFinite()) reset(q_rad);
    sent = q_rad;
    return kMonitorNonFinite;
  }
  const std::uint8_t bad = violations_of(q_rad);
  if (bad == kMonitorOk) {
    sent = q_rad;
  } else {
    ++counters_.violations;
    if (bad & kMonitorPosition) ++counters_.position;
    if (bad & kMonitorVelocity) ++counters_.velocity;
    if (bad & kMonitorAcceleration) ++counters_.acceleration;
    if (bad & kMonitorNonFinite) ++counters_.non_finite;
    // Brake from the history: the velocity moves toward zero by at most qdd_max T this step.
    const double T = period_s_;
    for (int k = 0; k < kJoints; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double v = (q1_[k] - q2_[k]) / T;
      const double dv = std::min(std::abs(v), qdd_max_[i] * T);
      sent[k] = q1_[k] + (v - std::copysign(dv, v)) * T;
    }
  }
  q2_ = q1_;
  q1_ = sent;
  return bad;
}

}  // namespace juggler::core
