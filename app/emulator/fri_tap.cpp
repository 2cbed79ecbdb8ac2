#include "emulator/fri_tap.hpp"

#include <limits>
#include <stdexcept>

namespace juggler::emu {
namespace {

const LinkFaultParams& in_place_only(const LinkFaultParams& p) {
  if (!LinkImpairment::supports_in_place(p)) {
    throw std::invalid_argument(
        "faults.fri.to_robot: delay, jitter, duplicates and reordering apply to the robot -> "
        "client direction only (faults.fri.to_client)");
  }
  return p;
}

}  // namespace

FriTap::FriTap(const LinkFaultParams& to_client, const LinkFaultParams& to_robot,
               std::uint64_t seed, const hal::Clock& clock)
    : to_client_(to_client, seed * 2 + 1), to_robot_(in_place_only(to_robot), seed * 2 + 2),
      clock_(clock) {}

bool FriTap::outgoing(std::span<const std::uint8_t> datagram) noexcept {
  if (to_client_.transparent()) return true;
  const hal::Nanos now = run_ns();
  to_client_.submit(datagram, now);
  // A datagram whose fate is "now, untouched" still goes through the queue: release sends it in
  // order with anything held back that is due.
  (void)release();
  return false;
}

bool FriTap::incoming(std::span<std::uint8_t> datagram) noexcept {
  return to_robot_.pass_in_place(datagram, run_ns());
}

int FriTap::release() noexcept {
  if (server_ == nullptr) return 0;
  return to_client_.release(run_ns(), [this](std::span<const std::uint8_t> d) {
    if (server_->send_raw(d) != hal::Status::kOk) ++send_failures_;
  });
}

hal::Nanos FriTap::next_release_ns() const noexcept {
  const hal::Nanos t = to_client_.next_release_ns();
  return t == std::numeric_limits<hal::Nanos>::max() ? t : t + start_ns_;
}

}  // namespace juggler::emu
