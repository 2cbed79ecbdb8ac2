#pragma once
// The FRI client: the HAL arm for the hil and lab deployments, talking FRI 1.x over UDP to a KUKA
// Sunrise controller (or to juggler-emulator's FriServer).
//
// The controller paces the loop: it sends a monitoring message every send period and expects one
// command message back per message, echoing its sequence counter, within the period. It applies
// only the answer to its newest message and holds its interpolator position otherwise.
//
// What the robot applied is the truth. Every state handed to the loop carries the robot's
// commanded (interpolator) positions of its last two periods, `q_commanded_rad` and
// `q_commanded_prev_rad` (equal when it held: a lost message, an answer it dropped as late, none
// sent), so the loop's limiter and monitor continue from what the robot did, never jumping over a
// held period. The same history feeds the client's own last stage, the wire monitor
// (hal::StreamMonitor, the arithmetic the core's monitor uses, with the configured limits): every
// command that leaves the socket in COMMANDING_ACTIVE, the loop's and every substitution the client
// makes, passes it per robot period. The client's substitutions (the start-up guard, an expired
// command, a latched fault, the robot's safety stop, the re-entry inhibit, deactivation) are
// braking steps from the robot's history, never an instant stop; a loop command the wire monitor
// refuses is replaced by the braking step and latches `wire_violation`.
//
// Rules after drake-iiwa-driver (drivers/fri/README.md, docs/protocol.md): start-up guard, command
// expiry, re-entry inhibit until rearm(), external-torque trip, quality below GOOD while engaged is
// a fault. Only the configured controller endpoint is heard and answered; a sequence jump beyond
// a bound is not followed unless a run of consecutive messages confirms it; a send period other
// than the configured one, or a reported position the robot cannot have (outside its limits, or
// moved faster than a joint can), latches a fault after which the client falls silent (it cannot
// know where the robot is, so it commands nothing; the controller holds by itself).
//
// Threads: everything runs on the loop thread; no thread of its own. Counters and statistics are
// plain members: read them on the loop thread or after the loop stopped.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"
#include "juggler/fri/time_sync.hpp"
#include "juggler/fri/udp.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/interfaces.hpp"
#include "juggler/hal/latency_histogram.hpp"
#include "juggler/hal/stream_monitor.hpp"

namespace juggler::fri {

struct FriClientParams {
  std::string local_address = "0.0.0.0";
  std::uint16_t local_port = 30200;  ///< 0: ephemeral (tests)
  std::string controller_address = "127.0.0.1";
  std::uint16_t controller_port = 30200;  ///< required, non-zero: only this endpoint is heard
  int n_joints = kMaxJoints;
  double send_period_s = 0.005;  ///< must be the controller's sendPeriod (whole ms)
  Framing framing = Framing::kFri1Bare;
  /// activate() waits this long for the controller's first valid monitoring message (the juggler
  /// is often started before the robot side), then fails naming what arrived instead. 0: no wait.
  double connect_timeout_s = 10.0;

  // drake-iiwa-driver's rules.
  double startup_guard_s = 0.25;  ///< after the first entry into COMMANDING_ACTIVE
  /// The wire monitor's position band: the joint limits minus this. Never wider than the core's
  /// position margin (the config refuses it), so a command the core accepts is never refused here.
  double clamp_margin_rad = 1.0 * 3.14159265358979323846 / 180.0;
  double command_expiry_s = 0.05;  ///< a command older than this (vs its state) brakes
  Joints q_min_rad{};              ///< the joints' position limits (required)
  Joints q_max_rad{};
  Joints qd_max_rad_s{};         ///< the joints' velocity limits (required)
  Joints qdd_max_rad_s2{};       ///< the joints' acceleration limits (required)
  double velocity_scale = 0.95;  ///< the wire monitor's fractions of those (the core's)
  double acceleration_scale = 1.0;
  Joints tau_external_trip_Nm{60, 60, 60, 30, 12, 12, 6};
  TimeSyncParams time_sync{};
  /// Judge the controller's period from the kernel receive times of its messages as well as from
  /// its sendPeriod field and its own stamps. Off only in lock-step tests, which are not paced in
  /// real time.
  bool check_arrival_period = true;
};

/// The client's own faults; each latches until rearm() and has a counter.
enum class ClientFault : std::uint8_t {
  kExternalTorque,    ///< |tau_external| above the trip threshold on some joint
  kQualityLow,        ///< connection quality below GOOD while commanding
  kSessionLost,       ///< the controller left COMMANDING_ACTIVE while we were commanding
  kRobotSafety,       ///< the controller reports a safety stop while commanding
  kNonFiniteCommand,  ///< the loop handed us a NaN or infinity
  kPeriodMismatch,    ///< the controller's send period is not the configured one: silent
  kImplausibleState,  ///< a reported position the robot cannot have: silent, never echoed
  kWireViolation,     ///< the wire monitor refused a loop command (replaced by the braking step)
  kCount,
};
inline constexpr std::size_t kClientFaultCount = static_cast<std::size_t>(ClientFault::kCount);
[[nodiscard]] const char* to_string(ClientFault f) noexcept;

struct FriClientCounters {
  RejectCounters rejected;                    ///< datagrams dropped, by reason (incl. kWrongSource)
  std::uint64_t received = 0;                 ///< valid monitoring messages
  std::uint64_t discarded_at_activation = 0;  ///< backlog since configure(), dropped by activate()
  std::uint64_t delivered = 0;                ///< states handed to the loop
  std::uint64_t duplicate = 0;                ///< same sequence counter as one already received
  std::uint64_t reordered = 0;                ///< older than the newest received (arrived late)
  std::uint64_t stale = 0;           ///< superseded by a newer one in the same drain (unanswered)
  std::uint64_t sequence_jumps = 0;  ///< off the sequence by more than the bound: not followed
  std::uint64_t resyncs = 0;         ///< a run of consecutive messages confirmed a new sequence
  std::uint64_t answers = 0;         ///< command messages sent
  std::uint64_t late = 0;    ///< answers sent more than one period after their state arrived
  std::uint64_t missed = 0;  ///< states received but never answered
  /// Answers sent after the next monitoring message had already arrived: the robot drops them.
  std::uint64_t superseded = 0;
  /// Commanding states in which the robot had not applied our last answer as sent (it held).
  std::uint64_t robot_held = 0;
  std::uint64_t wrong_reflected_seq = 0;  ///< send() for a state that is not the last delivered
  std::uint64_t guard_holds = 0;          ///< answers braked by the start-up guard
  std::uint64_t expired_holds = 0;        ///< answers braked because the command expired
  std::uint64_t inhibit_holds = 0;  ///< answers braked by the re-entry inhibit or deactivation
  std::uint64_t fault_holds = 0;    ///< answers braked because a client fault is latched
  std::uint64_t silent = 0;         ///< states left unanswered on purpose (period, implausible)
  std::uint64_t send_errors = 0;
  std::uint64_t receive_errors = 0;
  std::uint64_t period_mismatch = 0;  ///< messages whose sendPeriod differs from the configured one
  std::uint64_t implausible = 0;      ///< states whose reported positions the robot cannot have
  std::uint64_t rearms = 0;
  std::array<std::uint64_t, kClientFaultCount> faults{};  ///< by ClientFault, counted when raised
};

/// The fields the run summary reports (`fri_*`), as `f(name, value)`; not for the loop (names
/// are built). `delivered` is a diagnostic, not in it.
template <class F>
void for_each_field(const FriClientCounters& c, F&& f) {
  hal::named_fields<
      "states_received discarded_at_activation answers answers_late answers_missed states_stale "
      "states_duplicate states_reordered period_mismatch robot_held answers_superseded "
      "sequence_jumps resyncs wrong_reflected_seq guard_holds expired_holds inhibit_holds "
      "fault_holds silent implausible_states send_errors receive_errors rearms">(
      f, c.received, c.discarded_at_activation, c.answers, c.late, c.missed, c.stale, c.duplicate,
      c.reordered, c.period_mismatch, c.robot_held, c.superseded, c.sequence_jumps, c.resyncs,
      c.wrong_reflected_seq, c.guard_holds, c.expired_holds, c.inhibit_holds, c.fault_holds,
      c.silent, c.implausible, c.send_errors, c.receive_errors, c.rearms);
  for_each_rejected_field(c.rejected, f);
  for (std::size_t k = 0; k < kClientFaultCount; ++k) {
    f(std::string("fault_") + to_string(static_cast<ClientFault>(k)), c.faults[k]);
  }
}

class FriClient final : public hal::Arm {
 public:
  /// Consecutive messages on a new sequence that make the client follow it (a controller restart).
  static constexpr int kResyncRun = 5;
  /// Messages whose inter-arrival times decide the measured period (median).
  static constexpr int kPeriodWindow = 64;
  /// The period measured from arrival times (a window's median, off in two windows in a row) may
  /// differ from the configured one by this fraction (network and scheduling jitter), the one from
  /// the controller's own stamps (a window's lower quartile) by kStampTolerance.
  static constexpr double kPeriodTolerance = 0.3;
  static constexpr double kStampTolerance = 0.1;
  /// Kernel receive stamps older than this many periods are discarded (UdpSocket).
  static constexpr int kMaxStampAgePeriods = 4;

  /// `clock` must outlive the client and advance in real time (MonotonicClock in hil and lab).
  FriClient(FriClientParams params, const hal::Clock& clock);

  /// Opens and binds the socket. Throws std::runtime_error (bad address, port 0 for the
  /// controller, port in use, bad limits, a period that is not whole milliseconds in 1-100).
  void configure() override;
  /// Allows commands (the loop still needs COMMANDING_ACTIVE and the rules below).
  void activate() override;
  /// Stops applying the loop's commands: answers brake from the robot's history.
  void deactivate() override;

  /// Drains the socket, keeps the newest valid monitoring message and returns it as `out`
  /// (`stamp_ns`: the controller's timestamp mapped onto the HAL clock, else the receive time).
  /// Waits with ppoll until a newer state arrives or the HAL clock passes `deadline`.
  /// `q_commanded_rad` is the interpolator's position, `q_commanded_prev_rad` the one it reported
  /// for the period before (the same when that message never came: the robot then held).
  /// Mapping onto the HAL: session, quality as sent, except that the start-up guard reports
  /// kCommandingWait (commands do not take effect yet); safety kSafetyStop while a client fault is
  /// latched or the re-entry inhibit holds (rearm() needed), kEmergencyStop for the robot's
  /// SAFETY_STOP_LEVEL_0, kSafetyStop for its levels 1 and 2.
  [[nodiscard]] hal::Status await_state(hal::ArmState& out, hal::Nanos deadline) noexcept override;

  /// Answers the last delivered state. In MONITORING_*: a header-only message; COMMANDING_WAIT:
  /// the interpolator's position; COMMANDING_ACTIVE: `cmd.q` if the wire monitor passes it, else
  /// the braking step from the robot's history (also for the guard, an expired command, a latched
  /// fault, the inhibit, deactivation). Nothing at all (kRejected) after a period mismatch or an
  /// implausible state. kRejected (and the braking step answered) when `cmd.reflected_seq` is not
  /// the last delivered seq or `cmd.q` is not finite; kRejected when there is nothing to answer;
  /// kError when the datagram could not be sent.
  [[nodiscard]] hal::Status send(const hal::ArmCommand& cmd) noexcept override;

  [[nodiscard]] hal::Nanos period() const noexcept override { return period_ns_; }

  /// Clears the re-entry inhibit and latched faults on purpose (operator or supervisor decision).
  /// Faults whose condition persists (torque above threshold) latch again on the next state.
  /// Loop thread only.
  void rearm() noexcept;

  [[nodiscard]] const FriClientCounters& counters() const noexcept { return counters_; }
  /// The wire monitor: what left the socket in COMMANDING_ACTIVE, judged per robot period.
  [[nodiscard]] const hal::StreamCounters& wire_counters() const noexcept {
    return wire_.counters();
  }
  /// Receive-to-send latency of each answer.
  [[nodiscard]] const hal::LatencyHistogram& round_trip() const noexcept { return round_trip_; }
  [[nodiscard]] const TimeSync& time_sync() const noexcept { return sync_; }
  [[nodiscard]] bool fault_latched(ClientFault f) const noexcept {
    return latched_[static_cast<std::size_t>(f)];
  }
  [[nodiscard]] bool inhibited() const noexcept { return inhibited_; }
  /// The bound local endpoint (the chosen port when local_port is 0).
  [[nodiscard]] Endpoint local_endpoint() const noexcept { return socket_.local(); }
  /// Kernel receive stamps discarded as older than kMaxStampAgePeriods (or negative).
  [[nodiscard]] std::uint64_t discarded_stamps() const noexcept {
    return socket_.discarded_stamps();
  }
  /// The last monitoring message delivered (diagnostics).
  [[nodiscard]] const MonitorMsg& last_message() const noexcept { return last_; }
  /// When the kernel received the last delivered state, on the HAL clock (ns): its SO_TIMESTAMPNS
  /// stamp as an age (hal/receive_age.hpp) subtracted from the clock read after the receive, or
  /// that reading itself when the stamp was discarded. With the clock read when await_state
  /// returns, the loop's wake-up latency (juggler-latency). Loop thread; 0 before any state.
  [[nodiscard]] hal::Nanos last_receive_ns() const noexcept { return last_receive_ns_; }
  /// One line per latched fault that needs more than its name (the periods of a mismatch, the
  /// joint and value of an implausible state). Not for the loop thread (allocates).
  [[nodiscard]] std::vector<std::string> fault_lines() const;

 private:
  /// Reads every datagram waiting, accepting the valid ones; false on a receive error.
  [[nodiscard]] bool drain() noexcept;
  [[nodiscard]] bool state_pending() const noexcept { return have_newest_ && !newest_delivered_; }
  /// activate()'s wait for the first valid monitoring message (throws on timeout).
  void wait_for_controller();
  void accept(const MonitorMsg& m, hal::Nanos receive_ns) noexcept;
  void check_period(const MonitorMsg& m) noexcept;
  /// Faults a message whose positions the joints cannot have: beyond the limits, or further from
  /// `prev` (the message it follows, `periods` robot periods later; none after a resync) than the
  /// velocity limits allow.
  void check_plausible(const MonitorMsg& m, const MonitorMsg* prev, std::uint32_t periods) noexcept;
  void raise(ClientFault f) noexcept;
  [[nodiscard]] bool any_fault() const noexcept;
  [[nodiscard]] bool silenced() const noexcept;
  [[nodiscard]] bool transmit(const CommandMsg& c) noexcept;

  FriClientParams params_;
  const hal::Clock& clock_;
  hal::Nanos period_ns_;
  Endpoint controller_{};
  Endpoint last_wrong_source_{};  ///< the sender of the newest datagram not from the controller
  UdpSocket socket_;
  bool active_ = false;

  // Newest received message (with the robot position of the message before it, when that came),
  // and the one delivered to the loop.
  MonitorMsg newest_{};
  hal::Nanos newest_receive_ns_ = 0;
  bool have_newest_ = false;
  bool newest_delivered_ = true;
  Joints newest_prev_position_{};  // robot position reported in message newest_.seq - 1
  bool newest_prev_known_ = false;
  MonitorMsg last_{};
  hal::Nanos last_receive_ns_ = 0;
  bool have_last_ = false;
  bool last_answered_ = true;

  // The last answer that carried a position in COMMANDING_ACTIVE.
  Joints answered_q_{};
  std::uint32_t answered_seq_ = 0;
  hal::Nanos answered_ns_ = 0;
  bool have_answered_ = false;

  // A sequence line off the current one, confirmed by kResyncRun consecutive messages.
  std::uint32_t candidate_seq_ = 0;
  int candidate_run_ = 0;
  std::uint32_t max_jump_ = 1000;

  // The period as measured between consecutive messages: from their kernel receive times and
  // from the controller's own stamps.
  std::array<hal::Nanos, kPeriodWindow> intervals_{};
  int intervals_filled_ = 0;
  std::array<hal::Nanos, kPeriodWindow> stamp_intervals_{};
  int stamp_intervals_filled_ = 0;
  hal::Nanos measured_period_ns_ = 0;  // the last window's figures, for the fault's line
  hal::Nanos stamped_period_ns_ = 0;
  int arrival_off_windows_ = 0;  // consecutive windows off the configured period
  int stamp_off_windows_ = 0;
  std::uint32_t reported_period_ms_ = 0;
  std::uint32_t reported_multiplier_ = 1;

  // The first implausible report, for the fault's line.
  int implausible_joint_ = -1;
  double implausible_value_ = 0.0;
  double implausible_change_ = 0.0;
  bool implausible_ipo_ = true;

  // Session tracking and rules.
  Session prev_session_ = Session::kIdle;
  bool was_commanding_ = false;  // entered COMMANDING_ACTIVE before (since configure)
  bool inhibited_ = false;
  hal::Nanos guard_until_ns_ = 0;
  std::array<bool, kClientFaultCount> latched_{};

  std::uint32_t own_seq_ = 0;
  TimeSync sync_;
  hal::StreamMonitor wire_;
  hal::LatencyHistogram round_trip_;
  FriClientCounters counters_;
  std::array<hal::Nanos, kPeriodWindow> scratch_{};
  std::array<std::uint8_t, kMaxDatagramBytes + 1> rx_{};
  std::array<std::uint8_t, kMaxDatagramBytes> tx_{};
};

}  // namespace juggler::fri
