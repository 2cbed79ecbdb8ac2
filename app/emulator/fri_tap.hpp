#pragma once
// The FRI link's fault injection, hooked into the FriServer: monitoring messages (robot ->
// client) go through a queued LinkImpairment (loss, bursts, delay, jitter, duplicates, reorder,
// corruption, outage) and are sent when due by `release`; answers (client -> robot) go through an
// in-place one (loss, bursts, outage, corruption: FriServer has no way to take a datagram back
// later, so answers cannot be delayed or duplicated here).
//
// One thread (the emulator loop); noexcept and allocation-free after construction.
#include <cstdint>

#include "emulator/link_faults.hpp"
#include "juggler/fri/fri_server.hpp"

namespace juggler::emu {

/// The impairment's schedule runs on the server's clock minus the run's start, so the outage times
/// in the config are seconds into the run.
class FriTap final : public fri::WireTap {
 public:
  /// `to_robot` must satisfy LinkImpairment::supports_in_place (std::invalid_argument otherwise).
  /// `clock` is the server's; `start_ns` its time at the start of the run.
  FriTap(const LinkFaultParams& to_client, const LinkFaultParams& to_robot, std::uint64_t seed,
         const hal::Clock& clock);

  void attach(fri::FriServer& server, hal::Nanos start_ns) noexcept {
    server_ = &server;
    start_ns_ = start_ns;
  }

  bool outgoing(std::span<const std::uint8_t> datagram) noexcept override;
  bool incoming(std::span<std::uint8_t> datagram) noexcept override;

  /// Sends the held-back monitoring messages that are due. Returns how many went out.
  int release() noexcept;
  /// Server-clock time of the next held-back message, or the largest Nanos.
  [[nodiscard]] hal::Nanos next_release_ns() const noexcept;
  /// Nothing to do at all (both directions transparent).
  [[nodiscard]] bool transparent() const noexcept {
    return to_client_.transparent() && to_robot_.transparent();
  }

  [[nodiscard]] const LinkFaultStats& to_client_stats() const noexcept { return to_client_.stats(); }
  [[nodiscard]] const LinkFaultStats& to_robot_stats() const noexcept { return to_robot_.stats(); }
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  [[nodiscard]] hal::Nanos run_ns() const noexcept { return clock_.now() - start_ns_; }

  LinkImpairment to_client_;
  LinkImpairment to_robot_;
  const hal::Clock& clock_;
  fri::FriServer* server_ = nullptr;
  hal::Nanos start_ns_ = 0;
  std::uint64_t send_failures_ = 0;
};

}  // namespace juggler::emu
