#pragma once
// Kernel receive stamps as ages, for every driver that reads them (the FRI socket, the CAN reader).
//
// Linux stamps a datagram or frame on arrival (SO_TIMESTAMPNS) in CLOCK_REALTIME only, while the
// HAL clock is CLOCK_MONOTONIC. The stamp is therefore never used as a time: it becomes an age,
// against CLOCK_REALTIME read right after recvmsg, and the caller subtracts that age from its own
// HAL clock (arrival = clock.now() - age). Only a difference of two realtime readings a few
// periods apart is used, so the realtime clock's offset does not matter; a realtime step (NTP,
// an operator's `date`) between the two readings shows as an age that is negative or too large,
// and such a stamp is discarded: its age is taken as 0 (the datagram counts as received now) and
// the discard is counted.
//
// Header-only; no allocation; noexcept; any thread (a KernelStampAge belongs to one thread).
#include <cstdint>
#include <ctime>

#include "juggler/hal/types.hpp"

namespace juggler::hal {

/// One kernel stamp judged against the realtime clock read after it.
struct StampAge {
  Nanos age_ns = 0;        ///< how long ago the kernel received it; 0 when discarded
  bool discarded = false;  ///< the stamp was outside [0, max_age_ns] and is not used
};

/// The age of a kernel receive stamp, both readings on CLOCK_REALTIME (ns since the epoch):
/// `now_realtime_ns - stamp_realtime_ns` when it lies in [0, max_age_ns], else 0 and discarded.
/// Pure; saturating, so any stamp is safe.
[[nodiscard]] constexpr StampAge stamp_age(Nanos stamp_realtime_ns, Nanos now_realtime_ns,
                                           Nanos max_age_ns) noexcept {
  Nanos age = 0;
  if (__builtin_sub_overflow(now_realtime_ns, stamp_realtime_ns, &age) || age < 0 ||
      age > max_age_ns) {
    return StampAge{0, true};
  }
  return StampAge{age, false};
}

/// A timespec (as the kernel's cmsg and clock_gettime give it) in ns, saturating.
[[nodiscard]] constexpr Nanos timespec_ns(const timespec& t) noexcept {
  Nanos s = 0;
  Nanos r = 0;
  if (__builtin_mul_overflow(static_cast<Nanos>(t.tv_sec), kNanosPerSecond, &s) ||
      __builtin_add_overflow(s, static_cast<Nanos>(t.tv_nsec), &r)) {
    return t.tv_sec < 0 ? INT64_MIN : INT64_MAX;
  }
  return r;
}

/// The stateful helper a driver keeps next to its socket: the bound and the discard counter.
class KernelStampAge {
 public:
  /// Default bound: 1 s. A driver sets a few of its periods (the FRI client: 4 send periods).
  static constexpr Nanos kDefaultMaxAgeNs = kNanosPerSecond;

  explicit constexpr KernelStampAge(Nanos max_age_ns = kDefaultMaxAgeNs) noexcept
      : max_age_ns_(max_age_ns) {}

  /// The age of `kernel_stamp` (SCM_TIMESTAMPNS, CLOCK_REALTIME), reading CLOCK_REALTIME now:
  /// call it right after the recvmsg that returned the stamp. 0 (and counted) when discarded.
  [[nodiscard]] Nanos age_of(const timespec& kernel_stamp) noexcept {
    timespec now{};
    clock_gettime(CLOCK_REALTIME, &now);
    return judge(timespec_ns(kernel_stamp), timespec_ns(now));
  }
  /// The same with both realtime readings given (ns): for tests and for a caller that read the
  /// clock itself.
  [[nodiscard]] Nanos judge(Nanos stamp_realtime_ns, Nanos now_realtime_ns) noexcept {
    const StampAge a = stamp_age(stamp_realtime_ns, now_realtime_ns, max_age_ns_);
    if (a.discarded) ++discarded_;
    return a.age_ns;
  }

  /// Largest age accepted (ns); a negative bound discards every stamp.
  void set_max_age(Nanos max_age_ns) noexcept { max_age_ns_ = max_age_ns; }
  [[nodiscard]] Nanos max_age() const noexcept { return max_age_ns_; }
  /// Stamps discarded so far (negative age or above the bound).
  [[nodiscard]] std::uint64_t discarded() const noexcept { return discarded_; }

 private:
  Nanos max_age_ns_;
  std::uint64_t discarded_ = 0;
};

}  // namespace juggler::hal
