#pragma once
// A kernel receive stamp turned into an age. The contract is the one of the shared helper
// hal::KernelStampAge (hal/include/juggler/hal/receive_age.hpp); this one can be swapped for it:
// the kernel stamps a packet with CLOCK_REALTIME (SO_TIMESTAMPNS) as it arrives; the caller reads
// CLOCK_REALTIME right after recvmsg returned it; the age is the difference, valid only within
// [0, max_age_ns] (a realtime clock step, or no stamp, gives none: the caller discards and counts
// it). The caller then puts the arrival on its own clock as `hal_now - age`.
// Pure; noexcept; any thread.
#include <ctime>

#include "juggler/hal/types.hpp"

namespace juggler::can {

struct ReceiveAge {
  bool valid = false;
  hal::Nanos age_ns = 0;
};

[[nodiscard]] constexpr ReceiveAge receive_age(const timespec& kernel_stamp_realtime,
                                               const timespec& realtime_now,
                                               hal::Nanos max_age_ns) noexcept {
  const hal::Nanos age = (static_cast<hal::Nanos>(realtime_now.tv_sec) -
                          static_cast<hal::Nanos>(kernel_stamp_realtime.tv_sec)) *
                             hal::kNanosPerSecond +
                         (static_cast<hal::Nanos>(realtime_now.tv_nsec) -
                          static_cast<hal::Nanos>(kernel_stamp_realtime.tv_nsec));
  if (kernel_stamp_realtime.tv_sec == 0 && kernel_stamp_realtime.tv_nsec == 0) return {};
  if (age < 0 || age > max_age_ns) return {};
  return {true, age};
}

}  // namespace juggler::can
