#pragma once
// The FRI link's fault injection, hooked into the FriServer: monitoring messages (robot ->
// client) go through a queued LinkImpairment (loss, bursts, delay, jitter, duplicates, reorder,
// corruption, outage) and are sent when due by `release`; answers (client -> robot) go through an
// in-place one (loss, bursts, outage, corruption: FriServer has no way to take a datagram back
// later, so answers cannot be delayed or duplicated here).
//
// One thread (the emulator loop); noexcept and allocation-free after construction.
#include <array>
#include <cstddef>
#include <cstdint>

#include "emulator/link_faults.hpp"
#include "emulator/random.hpp"
#include "juggler/fri/fri_server.hpp"

namespace juggler::emu {

/// The impairment's schedule runs on the server's clock minus the run's start, so the outage times
/// in the config are seconds into the run.
/// Bad datagrams sent to the client besides the genuine ones (robot -> client), to prove they are
/// dropped and counted, never acted on. Each time `probability` fires after a monitoring message
/// goes out in COMMANDING_ACTIVE, one more datagram follows it, the kinds in turn: from a wrong
/// source (another port of the controller's address), truncated (a random prefix), oversized (the
/// message padded to 1600 bytes, over FRI's 1500), corrupted (random bytes XORed), with a wrong
/// message identifier (re-framed, so only the identifier is wrong).
struct JunkParams {
  double probability = 0.0;
};
enum class JunkKind : std::uint8_t {
  kWrongSource,
  kTruncated,
  kOversized,
  kCorrupted,
  kWrongIdentifier
};
inline constexpr std::size_t kJunkKinds = 5;
[[nodiscard]] const char* to_string(JunkKind k) noexcept;

class FriTap final : public fri::WireTap {
 public:
  /// `to_robot` must satisfy LinkImpairment::supports_in_place (std::invalid_argument otherwise).
  /// `clock` is the server's; `start_ns` its time at the start of the run.
  FriTap(const LinkFaultParams& to_client, const LinkFaultParams& to_robot, std::uint64_t seed,
         const hal::Clock& clock, JunkParams junk = {});

  /// After server.open(). Opens the wrong-source socket when junk is asked for (throws
  /// std::runtime_error if it cannot).
  void attach(fri::FriServer& server, hal::Nanos start_ns);

  bool outgoing(std::span<const std::uint8_t> datagram) noexcept override;
  bool incoming(std::span<std::uint8_t> datagram) noexcept override;

  /// Sends the held-back monitoring messages that are due. Returns how many went out.
  int release() noexcept;
  /// Server-clock time of the next held-back message, or the largest Nanos.
  [[nodiscard]] hal::Nanos next_release_ns() const noexcept;
  /// Nothing to do at all (both directions transparent).
  [[nodiscard]] bool transparent() const noexcept {
    return to_client_.transparent() && to_robot_.transparent() && !(junk_.probability > 0.0);
  }
  /// Bad datagrams sent, by kind (JunkKind order).
  [[nodiscard]] const std::array<std::uint64_t, kJunkKinds>& junk_sent() const noexcept {
    return junk_sent_;
  }

  [[nodiscard]] const LinkFaultStats& to_client_stats() const noexcept {
    return to_client_.stats();
  }
  [[nodiscard]] const LinkFaultStats& to_robot_stats() const noexcept { return to_robot_.stats(); }
  [[nodiscard]] std::uint64_t send_failures() const noexcept { return send_failures_; }

 private:
  [[nodiscard]] hal::Nanos run_ns() const noexcept { return clock_.now() - start_ns_; }
  void send_junk(std::span<const std::uint8_t> genuine) noexcept;

  LinkImpairment to_client_;
  LinkImpairment to_robot_;
  const hal::Clock& clock_;
  fri::FriServer* server_ = nullptr;
  hal::Nanos start_ns_ = 0;
  std::uint64_t send_failures_ = 0;
  JunkParams junk_;
  Random junk_rng_;
  std::size_t next_junk_ = 0;
  std::array<std::uint64_t, kJunkKinds> junk_sent_{};
  fri::UdpSocket wrong_source_;
  std::array<std::uint8_t, 1600> junk_buf_{};
};

}  // namespace juggler::emu
