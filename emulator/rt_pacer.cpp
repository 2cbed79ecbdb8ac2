#include "emulator/rt_pacer.hpp"

#include <cerrno>
#include <ctime>
#include <stdexcept>

namespace juggler::emu {

hal::Nanos monotonic_now_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::Nanos>(ts.tv_sec) * hal::kNanosPerSecond + ts.tv_nsec;
}

void sleep_until_ns(hal::Nanos t_ns) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / hal::kNanosPerSecond);
  ts.tv_nsec = static_cast<long>(t_ns % hal::kNanosPerSecond);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

RealTimePacer::RealTimePacer(hal::Nanos period_ns) : period_ns_(period_ns) {
  if (period_ns <= 0) throw std::invalid_argument("RealTimePacer: the period must be > 0");
}

hal::Nanos RealTimePacer::start() noexcept {
  start_ns_ = monotonic_now_ns();
  next_ns_ = start_ns_ + period_ns_;
  stats_ = {};
  return start_ns_;
}

hal::Nanos RealTimePacer::wait() noexcept {
  hal::Nanos now = monotonic_now_ns();
  if (now - next_ns_ >= period_ns_) {
    const hal::Nanos skipped = (now - next_ns_) / period_ns_;
    stats_.missed += static_cast<std::uint64_t>(skipped);
    next_ns_ += skipped * period_ns_;
  }
  sleep_until_ns(next_ns_);
  now = monotonic_now_ns();
  const hal::Nanos late = now - next_ns_;
  stats_.late_max_ns = late > stats_.late_max_ns ? late : stats_.late_max_ns;
  stats_.late_sum_ns += late;
  ++stats_.periods;
  const hal::Nanos woke_for = next_ns_;
  next_ns_ += period_ns_;
  return woke_for;
}

}  // namespace juggler::emu
