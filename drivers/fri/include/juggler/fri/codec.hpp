#pragma once
// The FRI 1.x message codec: plain C++ structs <-> protobuf bytes (our proto2 schema in
// drivers/fri/proto/fri.proto, encoded and decoded with nanopb; no heap).
//
// This layer handles one bare protobuf message. How a message sits in a datagram (FRI 1.x: bare;
// FRI 2.x: length + message + CRC-32) is the framing layer, framing.hpp.
//
// Every function here is noexcept, allocation-free and safe on any thread (no shared state);
// buffers belong to the caller. Decoding never reads outside `bytes`.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace juggler::fri {

inline constexpr std::uint32_t kMonitorMessageId = 0x245142;  ///< controller -> client
inline constexpr std::uint32_t kCommandMessageId = 0x34001;   ///< client -> controller
inline constexpr std::size_t kMaxDatagramBytes = 1500;
/// Joint storage in the structs (an iiwa has 7). The wire may carry up to any number; the decoder
/// compares the count with the expected one and rejects a mismatch.
inline constexpr int kMaxJoints = 7;
using Joints = std::array<double, kMaxJoints>;

// Wire enumerations (values are the wire numbers).
enum class Session : std::uint8_t {
  kIdle = 0,
  kMonitoringWait = 1,
  kMonitoringReady = 2,
  kCommandingWait = 3,
  kCommandingActive = 4,
};
enum class Quality : std::uint8_t { kPoor = 0, kFair = 1, kGood = 2, kExcellent = 3 };
enum class Safety : std::uint8_t { kNormal = 0, kStopLevel0 = 1, kStopLevel1 = 2, kStopLevel2 = 3 };
enum class OperationMode : std::uint8_t { kT1 = 0, kT2 = 1, kAutomatic = 2 };
enum class DriveState : std::uint8_t { kOff = 0, kTransitioning = 1, kActive = 2 };
enum class ControlMode : std::uint8_t {
  kPosition = 0,
  kCartesianImpedance = 1,
  kJointImpedance = 2,
  kNoControl = 3,
};
enum class ClientCommandMode : std::uint8_t { kNone = 0, kPosition = 1, kWrench = 2, kTorque = 3 };
enum class OverlayType : std::uint8_t { kNone = 0, kJoint = 1, kCartesian = 2 };

/// Why a datagram was rejected. `kNone` means accepted. One counter per reason (RejectCounters).
enum class Reject : std::uint8_t {
  kNone = 0,
  kTooShort,         ///< empty, or shorter than the framing needs
  kTooLong,          ///< more than kMaxDatagramBytes
  kFraming,          ///< framing layer: length or CRC mismatch (FRI 2.x)
  kParseError,       ///< not a valid protobuf message of this type (wire type, truncation, ...)
  kWrongIdentifier,  ///< messageIdentifier is not the expected one
  kMissingField,     ///< a required field (schema or what we need) is absent
  kWrongJointCount,  ///< a joint vector or numberOfJoints differs from the expected count
  kNonFinite,        ///< a NaN or infinite value
  kBadEnum,          ///< an enum value outside the known range
  kFieldOverflow,    ///< a string, IO list or transformation list larger than the schema bound
  kWrongSource,      ///< (client/server) from an address other than the configured peer
  kCount,
};
inline constexpr std::size_t kRejectCount = static_cast<std::size_t>(Reject::kCount);
[[nodiscard]] const char* to_string(Reject r) noexcept;

/// One counter per reject reason.
struct RejectCounters {
  std::array<std::uint64_t, kRejectCount> by_reason{};
  void count(Reject r) noexcept { ++by_reason[static_cast<std::size_t>(r)]; }
  [[nodiscard]] std::uint64_t operator[](Reject r) const noexcept {
    return by_reason[static_cast<std::size_t>(r)];
  }
  [[nodiscard]] std::uint64_t total() const noexcept {
    std::uint64_t n = 0;
    for (std::size_t i = 1; i < kRejectCount; ++i) n += by_reason[i];
    return n;
  }
};

/// Every reason but kNone as the summaries name it, `rejected_` + `to_string`: `f(name, count)`.
/// Not for the loop (names are built).
template <class F>
void for_each_rejected_field(const RejectCounters& c, F&& f) {
  for (std::size_t r = 1; r < kRejectCount; ++r) {
    f(std::string("rejected_") + to_string(static_cast<Reject>(r)), c.by_reason[r]);
  }
}

/// The monitoring message (controller -> client), the fields we use. Positions rad, torques N m.
/// Joint vectors hold `n_joints` valid entries (the expected count on decode).
struct MonitorMsg {
  std::uint32_t seq = 0;            ///< header.sequenceCounter
  std::uint32_t reflected_seq = 0;  ///< header.reflectedSequenceCounter

  bool has_robot_info = false;
  int n_joints = kMaxJoints;  ///< robotInfo.numberOfJoints (on decode: expected count)
  bool has_safety = false;
  Safety safety = Safety::kNormal;
  bool has_operation_mode = false;
  OperationMode operation_mode = OperationMode::kT1;
  int n_drive_states = 0;
  std::array<DriveState, kMaxJoints> drive_state{};
  bool has_control_mode = false;
  ControlMode control_mode = ControlMode::kPosition;

  bool has_connection_info = false;
  Session session = Session::kIdle;
  Quality quality = Quality::kPoor;
  bool has_send_period = false;
  std::uint32_t send_period_ms =
      0;  ///< FRI's sendPeriod, in the wire's unit (whole ms; send_period.hpp)
  bool has_receive_multiplier = false;
  std::uint32_t receive_multiplier = 0;

  bool has_q_measured = false;
  Joints q_measured{};
  bool has_tau_measured = false;
  Joints tau_measured{};
  bool has_q_commanded = false;  ///< commandedJointPosition (FRI 1.x only)
  Joints q_commanded{};
  bool has_tau_commanded = false;
  Joints tau_commanded{};
  bool has_tau_external = false;
  Joints tau_external{};
  bool has_stamp = false;
  std::uint32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;

  bool has_ipo = false;  ///< ipoData present
  bool has_ipo_q = false;
  Joints ipo_q{};  ///< the interpolator's joint position
  bool has_client_command_mode = false;
  ClientCommandMode client_command_mode = ClientCommandMode::kNone;
  bool has_overlay_type = false;
  OverlayType overlay_type = OverlayType::kNone;
  bool has_tracking_performance = false;
  double tracking_performance = 0.0;
};

/// The command message (client -> controller).
struct CommandMsg {
  std::uint32_t seq = 0;            ///< the client's own counter from 0
  std::uint32_t reflected_seq = 0;  ///< echoes the monitoring message's sequenceCounter
  int n_joints = kMaxJoints;
  bool has_joint_position = false;
  Joints q{};  ///< commandData.jointPosition (rad)
  bool has_joint_torque = false;
  Joints tau{};  ///< commandData.jointTorque (N m)
};

enum class EncodeStatus : std::uint8_t {
  kOk,
  kBufferTooSmall,
  kNonFinite,  ///< refused: a NaN or infinite value would have left
  kBadJointCount,
  kError,
};
[[nodiscard]] const char* to_string(EncodeStatus s) noexcept;

struct EncodeResult {
  EncodeStatus status = EncodeStatus::kError;
  std::size_t size = 0;  ///< bytes written on kOk
};

/// Writes `msg` as an FRIMonitoringMessage into `out`. Fields without their `has_` flag are left
/// out (header, connection info and measured position always written). Joint values unpacked.
[[nodiscard]] EncodeResult encode_monitor(const MonitorMsg& msg,
                                          std::span<std::uint8_t> out) noexcept;

/// Writes `msg` as an FRICommandMessage into `out`. Joint values unpacked. Non-finite refused.
[[nodiscard]] EncodeResult encode_command(const CommandMsg& msg,
                                          std::span<std::uint8_t> out) noexcept;

/// Reads an FRIMonitoringMessage. Checks: size, protobuf validity and required fields,
/// identifier kMonitorMessageId, that connectionInfo and measuredJointPosition are present, every
/// joint vector present has `expected_joints` values (numberOfJoints too, if sent), values finite,
/// enums known. On anything but kNone `out` holds unspecified data.
[[nodiscard]] Reject decode_monitor(std::span<const std::uint8_t> bytes, MonitorMsg& out,
                                    int expected_joints = kMaxJoints) noexcept;

/// Reads an FRICommandMessage, with the same checks (identifier kCommandMessageId; joint vectors
/// present must have `expected_joints` values).
[[nodiscard]] Reject decode_command(std::span<const std::uint8_t> bytes, CommandMsg& out,
                                    int expected_joints = kMaxJoints) noexcept;

}  // namespace juggler::fri
