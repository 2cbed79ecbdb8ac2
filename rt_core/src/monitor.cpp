#include "juggler/core/monitor.hpp"

namespace juggler::core {

hal::StreamLimits stream_limits(const RobotModel& model, const IkParams& params) noexcept {
  hal::StreamLimits l{};
  for (std::size_t i = 0; i < static_cast<std::size_t>(kJoints); ++i) {
    const Joint& j = model.joints[i];
    l.lo_rad[i] = j.q_min_rad + params.position_margin_rad;
    l.hi_rad[i] = j.q_max_rad - params.position_margin_rad;
    l.v_max_rad_s[i] = j.qd_max_rad_s * params.velocity_scale;
    l.a_max_rad_s2[i] = j.qdd_max_rad_s2 * params.acceleration_scale;
  }
  return l;
}

}  // namespace juggler::core
