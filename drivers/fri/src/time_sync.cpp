#include "juggler/fri/time_sync.hpp"

namespace juggler::fri {

hal::Nanos TimeSync::update(hal::Nanos robot_ns, hal::Nanos receive_ns) noexcept {
  const hal::Nanos sample = receive_ns - robot_ns;  // offset + transport delay (>= offset)
  if (!have_) {
    have_ = true;
    offset_ns_ = sample;
    last_robot_ns_ = robot_ns;
    base_robot_ns_ = robot_ns;
    base_offset_ns_ = sample;
    return receive_ns;
  }
  if (robot_ns < last_robot_ns_) {
    ++backwards_;
    const hal::Nanos mapped = robot_ns + offset_ns_;
    return mapped < receive_ns ? mapped : receive_ns;
  }
  const hal::Nanos dt = robot_ns - last_robot_ns_;
  last_robot_ns_ = robot_ns;
  if (sample <= offset_ns_) {
    offset_ns_ = sample;  // a faster packet: the true offset is at most this
  } else {
    const auto rise = static_cast<hal::Nanos>(params_.rise_per_s * static_cast<double>(dt));
    offset_ns_ = sample < offset_ns_ + rise ? sample : offset_ns_ + rise;
  }
  const hal::Nanos baseline = robot_ns - base_robot_ns_;
  if (hal::to_seconds(baseline) >= params_.drift_baseline_s) {
    drift_ = static_cast<double>(offset_ns_ - base_offset_ns_) / static_cast<double>(baseline);
    base_robot_ns_ = robot_ns;
    base_offset_ns_ = offset_ns_;
  }
  const hal::Nanos mapped = robot_ns + offset_ns_;
  return mapped < receive_ns ? mapped : receive_ns;
}

}  // namespace juggler::fri
