#include "juggler/fri/time_sync.hpp"

namespace juggler::fri {

hal::Nanos TimeSync::update(hal::Nanos robot_ns, hal::Nanos receive_ns) noexcept {
  const hal::Nanos sample = receive_ns - robot_ns;  // offset + transport delay (>= offset)
  if (!have_) {
    have_ = true;
    adopt(robot_ns, receive_ns, sample);
    return receive_ns;
  }
  const hal::Nanos gate = hal::to_nanos(params_.outlier_gate_s);
  const bool forward = robot_ns > last_robot_ns_;
  if (!forward) ++backwards_;
  const hal::Nanos r = sample - offset_ns_;
  // A run of outliers is a candidate estimate of its own (its lowest sample); a message fits it
  // when it is not far below that and its stamp goes forward within the run.
  const bool fits_run =
      run_count_ > 0 && robot_ns > run_last_robot_ns_ && sample - run_min_ >= -gate;
  // Late (above the gate) but going forward is a delayed message, unless a run that began with
  // a stamp going backwards (the clock re-set back) is under way and it fits that run.
  const bool outlier = !forward || r < -gate || (r > gate && run_high_ && fits_run);

  if (!outlier) {
    run_count_ = 0;
    const hal::Nanos elapsed = receive_ns > last_receive_ns_ ? receive_ns - last_receive_ns_ : 0;
    if (r <= 0) {
      offset_ns_ = sample;  // a faster message: the true offset is at most this
    } else {
      const auto rise = static_cast<hal::Nanos>(params_.rise_per_s * static_cast<double>(elapsed));
      offset_ns_ += r < rise ? r : rise;
    }
    last_robot_ns_ = robot_ns;
    last_receive_ns_ = receive_ns;
    const hal::Nanos baseline = robot_ns - base_robot_ns_;
    if (hal::to_seconds(baseline) >= params_.drift_baseline_s) {
      drift_ = static_cast<double>(offset_ns_ - base_offset_ns_) / static_cast<double>(baseline);
      base_robot_ns_ = robot_ns;
      base_offset_ns_ = offset_ns_;
    }
    const hal::Nanos mapped =
        robot_ns + offset_ns_ < receive_ns ? robot_ns + offset_ns_ : receive_ns;
    last_delay_ns_ = receive_ns - mapped;
    return mapped;
  }

  ++outliers_;
  if (fits_run) {
    ++run_count_;
    if (sample < run_min_) run_min_ = sample;
  } else {
    run_count_ = 1;
    run_min_ = sample;
    run_high_ = !forward;  // only a stamp going backwards can begin a step up
  }
  run_last_robot_ns_ = robot_ns;
  if (run_count_ >= params_.step_confirm_messages) {
    // The robot's clock was re-set: re-base on the run's fastest message.
    ++steps_;
    adopt(robot_ns, receive_ns, run_min_);
    const hal::Nanos mapped =
        robot_ns + offset_ns_ < receive_ns ? robot_ns + offset_ns_ : receive_ns;
    last_delay_ns_ = receive_ns - mapped;
    return mapped;
  }
  // Its stamp cannot be believed: it was sent about as long before its receipt as the last
  // consistent message was.
  return receive_ns - last_delay_ns_;
}

void TimeSync::adopt(hal::Nanos robot_ns, hal::Nanos receive_ns, hal::Nanos offset_ns) noexcept {
  offset_ns_ = offset_ns;
  last_robot_ns_ = robot_ns;
  last_receive_ns_ = receive_ns;
  last_delay_ns_ = receive_ns - robot_ns - offset_ns;
  if (last_delay_ns_ < 0) last_delay_ns_ = 0;
  base_robot_ns_ = robot_ns;
  base_offset_ns_ = offset_ns;
  run_count_ = 0;
}

}  // namespace juggler::fri
