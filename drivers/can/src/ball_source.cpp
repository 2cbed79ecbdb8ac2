#include "juggler/can/ball_source.hpp"

#include <ctime>
#include <limits>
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

namespace {

// HAL time minus CLOCK_REALTIME, from the tightest of three (HAL, realtime, HAL) reads: one offset
// per poll maps every frame of the poll, so their order and spacing are the kernel stamps' own (a
// pair of clock reads per frame would add the jitter of a preemption between the two reads).
hal::Nanos hal_minus_realtime(const hal::Clock& clock) noexcept {
  hal::Nanos best_window = std::numeric_limits<hal::Nanos>::max(), offset = 0;
  for (int i = 0; i < 3; ++i) {
    const hal::Nanos a = clock.now();
    timespec rt{};
    clock_gettime(CLOCK_REALTIME, &rt);
    const hal::Nanos b = clock.now();
    if (b - a < best_window) {
      best_window = b - a;
      offset = a + (b - a) / 2 -
               (static_cast<hal::Nanos>(rt.tv_sec) * hal::kNanosPerSecond + rt.tv_nsec);
    }
  }
  return offset;
}

hal::Nanos to_ns(const timespec& t) noexcept {
  return static_cast<hal::Nanos>(t.tv_sec) * hal::kNanosPerSecond + t.tv_nsec;
}

}  // namespace

template <class Put>
int CanBallSource::drain(std::size_t room, Put&& put) noexcept {
  if (!socket_.is_open() || failed_ || bus_off_) return -1;
  if (!started_) {
    assembler_.start(clock_.now());
    started_ = true;
  }
  bool have_offset = false;
  hal::Nanos offset = 0;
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
    // The frame arrived `age` before `rt_now`; on the HAL clock, rt_now + offset.
    if (!have_offset) {
      offset = hal_minus_realtime(clock_);
      have_offset = true;
    }
    const hal::Nanos receive_hal = to_ns(rt_now) + offset - age.age_ns;
    CanSample s;
    if (assembler_.process(f, receive_hal, s) == Verdict::kAccepted) {
      counters_.age_at_poll.add(clock_.now() - s.obs.capture_stamp_ns);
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
    while (k > 0 &&
           out[static_cast<std::size_t>(k - 1)].capture_stamp_ns > s.obs.capture_stamp_ns) {
      out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
      --k;
    }
    out[static_cast<std::size_t>(k)] = s.obs;
  });
}

int CanBallSource::poll_samples(std::span<CanSample> out) noexcept {
  return drain(out.size(), [&out](int written, const CanSample& s) {
    int k = written;
    while (k > 0 &&
           out[static_cast<std::size_t>(k - 1)].obs.capture_stamp_ns > s.obs.capture_stamp_ns) {
      out[static_cast<std::size_t>(k)] = out[static_cast<std::size_t>(k - 1)];
      --k;
    }
    out[static_cast<std::size_t>(k)] = s;
  });
}

}  // namespace juggler::can
