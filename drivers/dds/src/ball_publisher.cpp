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
    detail::acquire_domain(params_);
    domain_held_ = true;
    participant_ = detail::check(dds_create_participant(params_.domain_id, nullptr, nullptr),
                                 "dds_create_participant");
    topic_ = detail::check(dds_create_topic(participant_, &juggler_dds_wire_BallObservation_desc,
                                            params_.ball_topic.c_str(), nullptr, nullptr),
                           "dds_create_topic (ball)");
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    // The writer must not dispose the instance when it goes: the reader would see an invalid
    // sample per tracker shutdown, which is noise (unregistering alone is enough).
    dds_qset_writer_data_lifecycle(qos, false);
    writer_ = dds_create_writer(participant_, topic_, qos, nullptr);
    dds_delete_qos(qos);
    detail::check(writer_, "dds_create_writer (ball)");
    juggler_dds_wire_BallObservation key{};
    key.tracker_id = params_.tracker_id;
    dds_instance_handle_t ih = 0;
    detail::check(dds_register_instance(writer_, &ih, &key), "dds_register_instance (ball)");
    instance_ = ih;
  } catch (...) {
    shutdown();
    throw;
  }
}

void DdsBallPublisher::shutdown() noexcept {
  if (participant_ > 0) dds_delete(participant_);
  participant_ = topic_ = writer_ = 0;
  instance_ = 0;
  if (domain_held_) detail::release_domain(params_.domain_id);
  domain_held_ = false;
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
