#pragma once
// The FRI client: the HAL arm for the hil and lab deployments, talking FRI 1.x over UDP to a KUKA
// Sunrise controller (or to juggler-emulator's FriServer).
//
// The controller paces the loop: it sends a monitoring message every send period and expects one
// command message back per message, echoing its sequence counter, within the period.
// Rules after drake-iiwa-driver (see drivers/fri/README.md): start-up guard, clamp with a margin,
// command expiry into a hold, re-entry inhibit until rearm(), external-torque trip, connection
// quality below GOOD while engaged is a fault. Every fault kind has its counter.
//
// Threads: everything runs on the loop thread; no thread of its own. Counters and statistics are
// plain members: read them on the loop thread or after the loop stopped.
#include <array>
#include <cstdint>
#include <string>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"
#include "juggler/hal/latency_histogram.hpp"
#include "juggler/fri/time_sync.hpp"
#include "juggler/fri/udp.hpp"
#include "juggler/hal/interfaces.hpp"

namespace juggler::fri {

struct FriClientParams {
  std::string local_address = "0.0.0.0";
  std::uint16_t local_port = 30200;         ///< 0: ephemeral (tests)
  std::string controller_address = "127.0.0.1";
  std::uint16_t controller_port = 0;        ///< 0: any source port of the controller's address
  int n_joints = kMaxJoints;
  double send_period_s = 0.005;             ///< must match the controller's sendPeriod
  Framing framing = Framing::kFri1Bare;

  // drake-iiwa-driver's rules.
  double startup_guard_s = 0.25;            ///< after the first entry into COMMANDING_ACTIVE
  double clamp_margin_rad = 1.0 * 3.14159265358979323846 / 180.0;
  double command_expiry_s = 0.05;           ///< a command older than this (vs its state) -> hold
  Joints q_min_rad{};                       ///< joint limits the clamp uses (required)
  Joints q_max_rad{};
  Joints tau_external_trip_Nm{60, 60, 60, 30, 12, 12, 6};
  TimeSyncParams time_sync{};
};

/// The client's own faults; each latches until rearm() and has a counter.
enum class ClientFault : std::uint8_t {
  kExternalTorque,  ///< |tau_external| above the trip threshold on some joint
  kQualityLow,      ///< connection quality below GOOD while commanding
  kSessionLost,     ///< the controller left COMMANDING_ACTIVE while we were commanding
  kRobotSafety,     ///< the controller reports a safety stop while commanding
  kNonFiniteCommand,///< the loop handed us a NaN or infinity
  kCount,
};
inline constexpr std::size_t kClientFaultCount = static_cast<std::size_t>(ClientFault::kCount);
[[nodiscard]] const char* to_string(ClientFault f) noexcept;

struct FriClientCounters {
  RejectCounters rejected;            ///< datagrams dropped, by reason (incl. kWrongSource)
  std::uint64_t received = 0;         ///< valid monitoring messages
  std::uint64_t discarded_at_activation = 0;  ///< backlog since configure(), dropped by activate()
  std::uint64_t delivered = 0;        ///< states handed to the loop
  std::uint64_t duplicate = 0;        ///< same sequence counter as one already received
  std::uint64_t reordered = 0;        ///< older than the newest received (arrived late)
  std::uint64_t stale = 0;            ///< superseded by a newer one in the same drain (unanswered)
  std::uint64_t answers = 0;          ///< command messages sent
  std::uint64_t late = 0;             ///< answers sent more than one period after their state arrived
  std::uint64_t missed = 0;           ///< states received but never answered
  std::uint64_t wrong_reflected_seq = 0;  ///< send() for a state that is not the last delivered
  std::uint64_t clamped = 0;          ///< commands clamped into the limits minus margin
  std::uint64_t guard_holds = 0;      ///< answers held by the start-up guard
  std::uint64_t expired_holds = 0;    ///< answers held because the command expired
  std::uint64_t inhibit_holds = 0;    ///< answers held by the re-entry inhibit or a latched fault
  std::uint64_t send_errors = 0;
  std::uint64_t receive_errors = 0;
  std::uint64_t period_mismatch = 0;  ///< messages whose sendPeriod differs from the configured one
  std::uint64_t rearms = 0;
  std::array<std::uint64_t, kClientFaultCount> faults{};  ///< by ClientFault, counted when raised
};

class FriClient final : public hal::Arm {
 public:
  /// `clock` must outlive the client and advance in real time (SteadyClock in hil and lab).
  FriClient(FriClientParams params, const hal::Clock& clock);

  /// Opens and binds the socket. Throws std::runtime_error (bad address, port in use, bad limits).
  void configure() override;
  /// Allows commands (the loop still needs COMMANDING_ACTIVE and the rules below).
  void activate() override;
  /// Stops applying commands: answers hold the position until the socket closes.
  void deactivate() override;

  /// Drains the socket, keeps the newest valid monitoring message and returns it as `out`
  /// (stamp: the controller's timestamp mapped onto the HAL clock, else the receive time).
  /// Waits with ppoll until a newer state arrives or the HAL clock passes `deadline`.
  /// Mapping onto the HAL: session, quality as sent, except that the start-up guard reports
  /// kCommandingWait (commands do not take effect yet); safety kSafetyStop while a client fault is
  /// latched or the re-entry inhibit holds (rearm() needed), kEmergencyStop for the robot's
  /// SAFETY_STOP_LEVEL_0, kSafetyStop for its levels 1 and 2.
  [[nodiscard]] hal::Status await_state(hal::ArmState& out, hal::Nanos deadline) noexcept override;

  /// Answers the last delivered state. In MONITORING_*: a header-only message; COMMANDING_WAIT:
  /// the interpolator's position; COMMANDING_ACTIVE: `cmd.q` clamped to the limits minus margin,
  /// or the hold position (guard, expiry, inhibit, fault, deactivated). kRejected (and the hold
  /// answered) when `cmd.reflected_seq` is not the last delivered seq or `cmd.q` is not finite;
  /// kRejected when there is nothing to answer; kError when the datagram could not be sent.
  [[nodiscard]] hal::Status send(const hal::ArmCommand& cmd) noexcept override;

  [[nodiscard]] hal::Nanos period() const noexcept override { return period_ns_; }

  /// Clears the re-entry inhibit and latched faults on purpose (operator or supervisor decision).
  /// Faults whose condition persists (torque above threshold) latch again on the next state.
  /// The hold position becomes the interpolator's current position. Loop thread only.
  void rearm() noexcept;

  [[nodiscard]] const FriClientCounters& counters() const noexcept { return counters_; }
  /// Receive-to-send latency of each answer.
  [[nodiscard]] const hal::LatencyHistogram& round_trip() const noexcept { return round_trip_; }
  [[nodiscard]] const TimeSync& time_sync() const noexcept { return sync_; }
  [[nodiscard]] bool fault_latched(ClientFault f) const noexcept {
    return latched_[static_cast<std::size_t>(f)];
  }
  [[nodiscard]] bool inhibited() const noexcept { return inhibited_; }
  /// The bound local endpoint (the chosen port when local_port is 0).
  [[nodiscard]] Endpoint local_endpoint() const noexcept { return socket_.local(); }
  /// The last monitoring message delivered (diagnostics).
  [[nodiscard]] const MonitorMsg& last_message() const noexcept { return last_; }

 private:
  void accept(const MonitorMsg& m, hal::Nanos receive_ns) noexcept;
  void raise(ClientFault f) noexcept;
  [[nodiscard]] bool any_fault() const noexcept;
  [[nodiscard]] bool transmit(const CommandMsg& c) noexcept;

  FriClientParams params_;
  const hal::Clock& clock_;
  hal::Nanos period_ns_;
  Endpoint controller_{};
  Endpoint reply_to_{};
  UdpSocket socket_;
  bool active_ = false;

  // Newest received message, and the one delivered to the loop.
  MonitorMsg newest_{};
  hal::Nanos newest_receive_ns_ = 0;
  bool have_newest_ = false;
  bool newest_delivered_ = true;
  MonitorMsg last_{};
  hal::Nanos last_receive_ns_ = 0;
  bool have_last_ = false;
  bool last_answered_ = true;

  // Session tracking and rules.
  Session prev_session_ = Session::kIdle;
  bool was_commanding_ = false;     // entered COMMANDING_ACTIVE before (since configure)
  bool inhibited_ = false;
  hal::Nanos guard_until_ns_ = 0;
  bool guard_started_ = false;
  Joints hold_q_{};
  bool have_hold_ = false;
  std::array<bool, kClientFaultCount> latched_{};

  std::uint32_t own_seq_ = 0;
  TimeSync sync_;
  hal::LatencyHistogram round_trip_;
  FriClientCounters counters_;
  std::array<std::uint8_t, kMaxDatagramBytes + 1> rx_{};
  std::array<std::uint8_t, kMaxDatagramBytes> tx_{};
};

}  // namespace juggler::fri
