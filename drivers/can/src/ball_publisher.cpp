#include "juggler/can/ball_publisher.hpp"

#include <stdexcept>

namespace juggler::can {

CanBallPublisher::CanBallPublisher(const CanPublisherParams& params) : params_(params) {
  if (!valid_id_base(params_.id_base)) {
    throw std::runtime_error(
        "can: id_base must be even and leave room for 16 trackers below 0x800");
  }
  if (params_.tracker_id > kMaxTrackerId) throw std::runtime_error("can: tracker_id must be 0..15");
}

void CanBallPublisher::configure() {
  CanSocket::Options o;
  o.filter = true;  // no ids: a sender receives nothing
  o.error_frames = false;
  socket_.open(params_.interface, o);
}

bool CanBallPublisher::publish(TrackerSample sample) noexcept {
  if (!socket_.is_open()) {
    ++failed_;
    return false;
  }
  sample.tracker_id = params_.tracker_id;
  sample.counter = counter_++;
  Frame pos, status;
  encode(sample, params_.id_base, pos, status);
  const bool ok =
      socket_.write(pos) == CanSocket::Io::kOk && socket_.write(status) == CanSocket::Io::kOk;
  if (ok) {
    ++published_;
  } else {
    ++failed_;
  }
  return ok;
}

}  // namespace juggler::can
