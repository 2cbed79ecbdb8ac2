#include "juggler/can/ball_source.hpp"

#include <stdexcept>
#include <string>

#include "juggler/can/receive_age.hpp"

namespace juggler::can {

CanBallSource::CanBallSource(const CanParams& params, const hal::Clock& clock)
    : params_(params), clock_(clock), assembler_(params.check) {
  if (const char* why = invalid_params(params_.check); why[0] != '\0') {
    throw std::runtime_error(std::string("can: ") + why);
  }
  for (std::size_t i = 0; i < params_.check.tracker_count; ++i) {
    const std::uint32_t t = params_.check.tracker_ids[i];
    ids_[id_count_++] = position_id(params_.check.id_base, t);
    ids_[id_count_++] = status_id(params_.check.id_base, t);
  }
}

void CanBallSource::configure() {
  socket_.close();
  CanSocket::Options o;
  o.ids = std::span<const std::uint32_t>(ids_.data(), id_count_);
  o.filter = params_.kernel_filter;
  o.error_frames = params_.error_frames;
  socket_.open(params_.interface, o);
  assembler_ = SampleAssembler(params_.check);
  counters_ = SourceCounters{};
  started_ = bus_off_ = failed_ = false;
  dropped_seen_ = 0;
}

void CanBallSource::activate() {
  assembler_.start(clock_.now());
  started_ = true;
}

void CanBallSource::deactivate() { socket_.close(); }

bool CanBallSource::wait(hal::Nanos timeout_ns) noexcept {
  return socket_.is_open() && socket_.wait_readable(timeout_ns);
}

template <class Put>
int CanBallSource::drain(std::size_t room, Put&& put) noexcept {
  if (!socket_.is_open() || failed_ || bus_off_) return -1;
  if (!started_) {
    assembler_.start(clock_.now());
    started_ = true;
  }
  int written = 0;
  for (std::size_t k = 0; k < kMaxFramesPerPoll && static_cast<std::size_t>(written) < room; ++k) {
    Frame f;
    timespec stamp{}, rt_now{};
    std::uint32_t dropped = dropped_seen_;
    const CanSocket::Io io = socket_.read(f, stamp, rt_now, dropped);
    if (io == CanSocket::Io::kWouldBlock) break;
    if (io == CanSocket::Io::kError) {
      ++counters_.read_errors;
      counters_.last_errno = socket_.last_errno();
      failed_ = true;
      return -1;
    }
    if (dropped != dropped_seen_) {
      counters_.kernel_dropped += dropped - dropped_seen_;
      dropped_seen_ = dropped;
    }
    if ((f.id & kErrFlag) != 0) {
      ++counters_.error_frames;
      const CanFaultBits bits = decode_error_frame(f);
      for (std::size_t i = 0; i < kCanFaultCount; ++i) {
        if (has(bits, static_cast<CanFault>(i))) ++counters_.faults[i];
      }
      if (has(bits, CanFault::kBusOff)) bus_off_ = true;
      continue;
    }
    const ReceiveAge age = receive_age(stamp, rt_now, kMaxReceiveAgeNs);
    if (!age.valid) {
      assembler_.note_bad_receive_stamp();
      continue;
    }
    // Read right after the realtime clock: the frame arrived `age` before this HAL time.
    const hal::Nanos hal_now = clock_.now();
    CanSample s;
    if (assembler_.process(f, hal_now - age.age_ns, s) == Verdict::kAccepted) {
      counters_.age_at_poll.add(hal_now - s.obs.capture_stamp);
      put(written, s);
      ++written;
    }
  }
  assembler_.check_silence(clock_.now());
  return bus_off_ ? -1 : written;
}

int CanBallSource::poll(std::span<hal::BallObservation> out) noexcept {
  return drain(out.size(), [&out](int written, const CanSample& s) {
    // Oldest first across trackers: insert by capture time (a handful per poll).
    int k = written;
    while (k > 0 && out[static_cast<std::size_t>(k - 1)].capture_stamp > s.obs.capture_stamp) {
      out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
      --k;
    }
    out[static_cast<std::size_t>(k)] = s.obs;
  });
}

int CanBallSource::poll_samples(std::span<CanSample> out) noexcept {
  return drain(out.size(), [&out](int written, const CanSample& s) {
    int k = written;
    while (k > 0 && out[static_cast<std::size_t>(k - 1)].obs.capture_stamp > s.obs.capture_stamp) {
      out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
      --k;
    }
    out[static_cast<std::size_t>(k)] = s;
  });
}

}  // namespace juggler::can
