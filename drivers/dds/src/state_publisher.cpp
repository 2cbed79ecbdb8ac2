#include "juggler/dds/state_publisher.hpp"

#include <dds/dds.h>

#include <stdexcept>

#include "domain.hpp"
#include "juggler/dds/wire/juggler_state.h"

namespace juggler::dds {

DdsStatePublisher::DdsStatePublisher(const DdsParams& params)
    : params_(params), decimator_(params.state_rate_hz) {}
DdsStatePublisher::~DdsStatePublisher() { shutdown(); }

void DdsStatePublisher::configure() {
  shutdown();
  try {
    detail::open_topic(params_, &juggler_dds_wire_JugglerState_desc, params_.state_topic, "state",
                       endpoint_);
    // Reliable so a monitor sees every cycle it can; max_blocking_time 0 so a slow reader makes a
    // write fail (counted) instead of stalling the telemetry thread.
    writer_ = detail::create_writer(
        endpoint_, {.reliable = true, .max_blocking_ns = 0, .keep_last = 64}, "state");
    const juggler_dds_wire_JugglerState key{};  // keyless: one instance
    (void)detail::register_instance(writer_, &key, "state");
  } catch (...) {
    shutdown();
    throw;
  }
}

void DdsStatePublisher::shutdown() noexcept {
  detail::close_topic(params_.domain_id, endpoint_);
  writer_ = 0;
}

void DdsStatePublisher::publish(const hal::CycleRecord& c) noexcept {
  if (writer_ <= 0) {
    ++failed_;
    return;
  }
  juggler_dds_wire_JugglerState w{};
  w.stamp_ns = c.stamp_ns;
  w.seq = c.seq;
  w.mode = c.mode;
  w.estimator_health = c.health;
  w.limit_flags = c.limit_flags;
  w.observations = c.observations;
  for (int i = 0; i < 3; ++i) {
    w.ball_position_m[i] = c.ball_position_m.v[i];
    w.ball_velocity_mps[i] = c.ball_velocity_mps.v[i];
    w.paddle_position_m[i] = c.paddle_position_m.v[i];
    w.paddle_normal[i] = c.paddle_normal.v[i];
  }
  for (int j = 0; j < hal::kJoints; ++j) {
    w.q_rad[j] = c.q_rad.v[j];
    w.q_cmd_rad[j] = c.q_cmd_rad.v[j];
    w.qd_cmd_rad_s[j] = c.qd_cmd_rad_s.v[j];
  }
  w.impacts = c.impacts;
  w.fault_bits = c.faults;
  w.compute_ns = c.compute_ns;
  if (dds_write(writer_, &w) < 0) {
    ++failed_;
    return;
  }
  ++published_;
}

void DdsStatePublisher::consume(const hal::TelemetryRow& row) {
  last_ = row.cycle;
  last_pending_ = !decimator_.take(row.cycle.stamp_ns);
  if (!last_pending_) publish(row.cycle);
}

void DdsStatePublisher::finish() {
  if (last_pending_ && decimator_.period_ns() > 0) publish(last_);
  last_pending_ = false;
}

std::uint32_t DdsStatePublisher::matched_readers() const noexcept {
  dds_publication_matched_status_t st{};
  if (writer_ <= 0 || dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

}  // namespace juggler::dds
