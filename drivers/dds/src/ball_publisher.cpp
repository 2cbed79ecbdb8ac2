#include "juggler/dds/ball_publisher.hpp"

#include <dds/dds.h>

#include <stdexcept>

#include "domain.hpp"
#include "juggler/dds/wire/ball.h"

namespace juggler::dds {

DdsBallPublisher::DdsBallPublisher(const DdsParams& params) : params_(params) {}
DdsBallPublisher::~DdsBallPublisher() { shutdown(); }

void DdsBallPublisher::configure() {
  shutdown();
  try {
    detail::open_topic(params_, &juggler_dds_wire_BallObservation_desc, params_.ball_topic, "ball",
                       endpoint_);
    // Best effort, keep last 1. The writer must not dispose the instance when it goes: the reader
    // would see an invalid sample per tracker shutdown, which is noise (unregistering alone is
    // enough).
    writer_ = detail::create_writer(endpoint_, {.dispose_unregistered = false}, "ball");
    juggler_dds_wire_BallObservation key{};
    key.tracker_id = params_.tracker_id;
    instance_ = detail::register_instance(writer_, &key, "ball");
  } catch (...) {
    shutdown();
    throw;
  }
}

void DdsBallPublisher::shutdown() noexcept {
  detail::close_topic(params_.domain_id, endpoint_);
  writer_ = 0;
  instance_ = 0;
}

bool DdsBallPublisher::publish(RawBallSample s) noexcept {
  if (writer_ <= 0) return false;
  juggler_dds_wire_BallObservation w{};
  w.tracker_id = params_.tracker_id;
  w.capture_ns = s.capture_ns;
  w.seq = s.seq;
  for (int i = 0; i < 3; ++i) w.position_m[i] = s.position_m[i];
  w.sigma_m = s.sigma_m;
  if (dds_write(writer_, &w) < 0) {
    ++failed_;
    return false;
  }
  ++published_;
  return true;
}

std::uint32_t DdsBallPublisher::matched_readers() const noexcept {
  dds_publication_matched_status_t st{};
  if (writer_ <= 0 || dds_get_publication_matched_status(writer_, &st) < 0) return 0;
  return st.current_count;
}

}  // namespace juggler::dds
