// FRI 1.x codec over nanopb. See codec.hpp for the contract.
#include "juggler/fri/codec.hpp"

#include <climits>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <pb_decode.h>
#include <pb_encode.h>
#include "fri.pb.h"

namespace juggler::fri {
namespace {

// ---- repeated doubles as callbacks (unpacked on encode; packed or unpacked on decode) ----

struct DoubleSink {
  double* data = nullptr;
  int capacity = 0;
  int count = 0;  // every element seen, also those beyond capacity
  bool non_finite = false;
};

struct DoubleSource {
  const double* data = nullptr;
  int count = 0;
};

// Called once per element: for an unpacked field with the element's 8 bytes, for a packed field
// repeatedly on the packed substream. Any wire type but 64-bit or packed fails the 8-byte read.
bool decode_double(pb_istream_t* stream, const pb_field_t* /*field*/, void** arg) {
  auto* sink = static_cast<DoubleSink*>(*arg);
  std::uint64_t raw = 0;
  if (!pb_decode_fixed64(stream, &raw)) return false;
  double value = 0.0;
  std::memcpy(&value, &raw, sizeof value);
  if (!std::isfinite(value)) sink->non_finite = true;
  if (sink->count < sink->capacity) sink->data[sink->count] = value;
  if (sink->count < INT_MAX) ++sink->count;
  return true;
}

// One tag + 8 bytes per element, like KUKA's client (nanopb's static arrays would pack).
bool encode_doubles(pb_ostream_t* stream, const pb_field_t* field, void* const* arg) {
  const auto* src = static_cast<const DoubleSource*>(*arg);
  for (int i = 0; i < src->count; ++i) {
    if (!pb_encode_tag_for_field(stream, field)) return false;
    if (!pb_encode_fixed64(stream, &src->data[i])) return false;
  }
  return true;
}

void attach_sink(fri_JointValues& jv, DoubleSink& sink, Joints& storage) {
  sink.data = storage.data();
  sink.capacity = kMaxJoints;
  jv.value.funcs.decode = &decode_double;
  jv.value.arg = &sink;
}

void attach_source(fri_JointValues& jv, DoubleSource& src, const Joints& values, int n) {
  src.data = values.data();
  src.count = n;
  jv.value.funcs.encode = &encode_doubles;
  jv.value.arg = &src;
}

bool all_finite(const Joints& v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[static_cast<std::size_t>(i)])) return false;
  }
  return true;
}

Reject reason_from_nanopb(const pb_istream_t& stream) {
  const char* msg = PB_GET_ERROR(&stream);
  if (std::strstr(msg, "required") != nullptr) return Reject::kMissingField;
  if (std::strstr(msg, "overflow") != nullptr && std::strstr(msg, "varint") == nullptr) {
    return Reject::kFieldOverflow;
  }
  return Reject::kParseError;
}

Reject check_size(std::span<const std::uint8_t> bytes) {
  if (bytes.empty()) return Reject::kTooShort;
  if (bytes.size() > kMaxDatagramBytes) return Reject::kTooLong;
  return Reject::kNone;
}

// A joint vector present on the wire must carry exactly the expected count and finite values.
Reject check_vector(bool present, const DoubleSink& sink, int expected) {
  if (!present) return Reject::kNone;
  if (sink.count != expected) return Reject::kWrongJointCount;
  if (sink.non_finite) return Reject::kNonFinite;
  return Reject::kNone;
}

// nanopb stores whatever number arrived in a C enum field; in C++ loading a value outside the
// enum's range is undefined, so read the raw bytes before checking.
template <typename E>
long long raw(const E& e) {
  std::underlying_type_t<E> v{};
  std::memcpy(&v, &e, sizeof v);
  return static_cast<long long>(v);
}

template <typename E>
bool enum_in(const E& e, E max) {
  const long long v = raw(e);
  return v >= 0 && v <= static_cast<long long>(max);
}

EncodeResult finish(bool ok, const pb_ostream_t& stream) {
  if (ok) return {EncodeStatus::kOk, stream.bytes_written};
  // nanopb reports a full buffer as "stream full"; anything else is ours.
  const char* msg = PB_GET_ERROR(&stream);
  if (std::strstr(msg, "full") != nullptr) return {EncodeStatus::kBufferTooSmall, 0};
  return {EncodeStatus::kError, 0};
}

}  // namespace

const char* to_string(Reject r) noexcept {
  switch (r) {
    case Reject::kNone: return "none";
    case Reject::kTooShort: return "too_short";
    case Reject::kTooLong: return "too_long";
    case Reject::kFraming: return "framing";
    case Reject::kParseError: return "parse_error";
    case Reject::kWrongIdentifier: return "wrong_identifier";
    case Reject::kMissingField: return "missing_field";
    case Reject::kWrongJointCount: return "wrong_joint_count";
    case Reject::kNonFinite: return "non_finite";
    case Reject::kBadEnum: return "bad_enum";
    case Reject::kFieldOverflow: return "field_overflow";
    case Reject::kWrongSource: return "wrong_source";
    case Reject::kCount: break;
  }
  return "unknown";
}

const char* to_string(EncodeStatus s) noexcept {
  switch (s) {
    case EncodeStatus::kOk: return "ok";
    case EncodeStatus::kBufferTooSmall: return "buffer_too_small";
    case EncodeStatus::kNonFinite: return "non_finite";
    case EncodeStatus::kBadJointCount: return "bad_joint_count";
    case EncodeStatus::kError: return "error";
  }
  return "unknown";
}

EncodeResult encode_monitor(const MonitorMsg& m, std::span<std::uint8_t> out) noexcept {
  const int n = m.n_joints;
  if (n < 1 || n > kMaxJoints || m.n_drive_states < 0 || m.n_drive_states > kMaxJoints) {
    return {EncodeStatus::kBadJointCount, 0};
  }
  fri_FRIMonitoringMessage pb = fri_FRIMonitoringMessage_init_zero;
  pb.header.messageIdentifier = kMonitorMessageId;
  pb.header.sequenceCounter = m.seq;
  pb.header.reflectedSequenceCounter = m.reflected_seq;

  if (m.has_robot_info) {
    pb.has_robotInfo = true;
    auto& ri = pb.robotInfo;
    ri.has_numberOfJoints = true;
    ri.numberOfJoints = n;
    ri.has_safetyState = m.has_safety;
    ri.safetyState = static_cast<fri_SafetyState>(m.safety);
    ri.driveState_count = static_cast<pb_size_t>(m.n_drive_states);
    for (int i = 0; i < m.n_drive_states; ++i) {
      ri.driveState[i] = static_cast<fri_DriveState>(m.drive_state[static_cast<std::size_t>(i)]);
    }
    ri.has_operationMode = m.has_operation_mode;
    ri.operationMode = static_cast<fri_OperationMode>(m.operation_mode);
    ri.has_controlMode = m.has_control_mode;
    ri.controlMode = static_cast<fri_ControlMode>(m.control_mode);
  }

  pb.has_connectionInfo = true;
  pb.connectionInfo.sessionState = static_cast<fri_FriSessionState>(m.session);
  pb.connectionInfo.quality = static_cast<fri_FriConnectionQuality>(m.quality);
  pb.connectionInfo.has_sendPeriod = m.has_send_period;
  pb.connectionInfo.sendPeriod = m.send_period_ms;
  pb.connectionInfo.has_receiveMultiplier = m.has_receive_multiplier;
  pb.connectionInfo.receiveMultiplier = m.receive_multiplier;

  DoubleSource q_src, tau_src, qc_src, tauc_src, ext_src, ipo_src;
  pb.has_monitorData = true;
  auto& md = pb.monitorData;
  md.has_measuredJointPosition = true;
  attach_source(md.measuredJointPosition, q_src, m.q_measured, n);
  md.has_measuredTorque = m.has_tau_measured;
  attach_source(md.measuredTorque, tau_src, m.tau_measured, n);
  md.has_commandedJointPosition = m.has_q_commanded;
  attach_source(md.commandedJointPosition, qc_src, m.q_commanded, n);
  md.has_commandedTorque = m.has_tau_commanded;
  attach_source(md.commandedTorque, tauc_src, m.tau_commanded, n);
  md.has_externalTorque = m.has_tau_external;
  attach_source(md.externalTorque, ext_src, m.tau_external, n);
  md.has_timestamp = m.has_stamp;
  md.timestamp.sec = m.stamp_sec;
  md.timestamp.nanosec = m.stamp_nanosec;

  if (m.has_ipo) {
    pb.has_ipoData = true;
    auto& ipo = pb.ipoData;
    ipo.has_jointPosition = m.has_ipo_q;
    attach_source(ipo.jointPosition, ipo_src, m.ipo_q, n);
    ipo.has_clientCommandMode = m.has_client_command_mode;
    ipo.clientCommandMode = static_cast<fri_ClientCommandMode>(m.client_command_mode);
    ipo.has_overlayType = m.has_overlay_type;
    ipo.overlayType = static_cast<fri_OverlayType>(m.overlay_type);
    ipo.has_trackingPerformance = m.has_tracking_performance;
    ipo.trackingPerformance = m.tracking_performance;
  }

  pb_ostream_t stream = pb_ostream_from_buffer(out.data(), out.size());
  const bool ok = pb_encode(&stream, fri_FRIMonitoringMessage_fields, &pb);
  return finish(ok, stream);
}

EncodeResult encode_command(const CommandMsg& c, std::span<std::uint8_t> out) noexcept {
  const int n = c.n_joints;
  if (n < 1 || n > kMaxJoints) return {EncodeStatus::kBadJointCount, 0};
  if ((c.has_joint_position && !all_finite(c.q, n)) ||
      (c.has_joint_torque && !all_finite(c.tau, n))) {
    return {EncodeStatus::kNonFinite, 0};
  }
  fri_FRICommandMessage pb = fri_FRICommandMessage_init_zero;
  pb.header.messageIdentifier = kCommandMessageId;
  pb.header.sequenceCounter = c.seq;
  pb.header.reflectedSequenceCounter = c.reflected_seq;
  DoubleSource q_src, tau_src;
  if (c.has_joint_position || c.has_joint_torque) {
    pb.has_commandData = true;
    pb.commandData.has_jointPosition = c.has_joint_position;
    attach_source(pb.commandData.jointPosition, q_src, c.q, n);
    pb.commandData.has_jointTorque = c.has_joint_torque;
    attach_source(pb.commandData.jointTorque, tau_src, c.tau, n);
  }
  pb_ostream_t stream = pb_ostream_from_buffer(out.data(), out.size());
  const bool ok = pb_encode(&stream, fri_FRICommandMessage_fields, &pb);
  return finish(ok, stream);
}

Reject decode_monitor(std::span<const std::uint8_t> bytes, MonitorMsg& m,
                      int expected_joints) noexcept {
  if (const Reject r = check_size(bytes); r != Reject::kNone) return r;
  if (expected_joints < 1 || expected_joints > kMaxJoints) return Reject::kWrongJointCount;

  fri_FRIMonitoringMessage pb = fri_FRIMonitoringMessage_init_zero;
  DoubleSink q_sink, tau_sink, qc_sink, tauc_sink, ext_sink, ipo_sink;
  auto& md = pb.monitorData;
  attach_sink(md.measuredJointPosition, q_sink, m.q_measured);
  attach_sink(md.measuredTorque, tau_sink, m.tau_measured);
  attach_sink(md.commandedJointPosition, qc_sink, m.q_commanded);
  attach_sink(md.commandedTorque, tauc_sink, m.tau_commanded);
  attach_sink(md.externalTorque, ext_sink, m.tau_external);
  attach_sink(pb.ipoData.jointPosition, ipo_sink, m.ipo_q);

  pb_istream_t stream = pb_istream_from_buffer(bytes.data(), bytes.size());
  if (!pb_decode(&stream, fri_FRIMonitoringMessage_fields, &pb)) return reason_from_nanopb(stream);

  if (pb.header.messageIdentifier != kMonitorMessageId) return Reject::kWrongIdentifier;
  if (!pb.has_connectionInfo || !pb.has_monitorData || !md.has_measuredJointPosition) {
    return Reject::kMissingField;
  }
  const int n = expected_joints;
  for (const auto& [present, sink] :
       {std::pair{md.has_measuredJointPosition, &q_sink},
        std::pair{md.has_measuredTorque, &tau_sink},
        std::pair{md.has_commandedJointPosition, &qc_sink},
        std::pair{md.has_commandedTorque, &tauc_sink}, std::pair{md.has_externalTorque, &ext_sink},
        std::pair{pb.has_ipoData && pb.ipoData.has_jointPosition, &ipo_sink}}) {
    if (const Reject r = check_vector(present, *sink, n); r != Reject::kNone) return r;
  }

  const auto& ci = pb.connectionInfo;
  if (!enum_in(ci.sessionState, fri_FriSessionState_COMMANDING_ACTIVE) ||
      !enum_in(ci.quality, fri_FriConnectionQuality_EXCELLENT)) {
    return Reject::kBadEnum;
  }

  m.seq = pb.header.sequenceCounter;
  m.reflected_seq = pb.header.reflectedSequenceCounter;
  m.n_joints = n;

  m.has_robot_info = pb.has_robotInfo;
  m.has_safety = false;
  m.has_operation_mode = false;
  m.has_control_mode = false;
  m.n_drive_states = 0;
  if (pb.has_robotInfo) {
    const auto& ri = pb.robotInfo;
    if (ri.has_numberOfJoints && ri.numberOfJoints != n) return Reject::kWrongJointCount;
    if (ri.driveState_count != 0 && ri.driveState_count != static_cast<pb_size_t>(n)) {
      return Reject::kWrongJointCount;
    }
    if ((ri.has_safetyState && !enum_in(ri.safetyState, fri_SafetyState_SAFETY_STOP_LEVEL_2)) ||
        (ri.has_operationMode && !enum_in(ri.operationMode, fri_OperationMode_AUTOMATIC_MODE)) ||
        (ri.has_controlMode && !enum_in(ri.controlMode, fri_ControlMode_NO_CONTROL))) {
      return Reject::kBadEnum;
    }
    for (pb_size_t i = 0; i < ri.driveState_count; ++i) {
      if (!enum_in(ri.driveState[i], fri_DriveState_ACTIVE)) return Reject::kBadEnum;
      m.drive_state[i] = static_cast<DriveState>(ri.driveState[i]);
    }
    m.n_drive_states = static_cast<int>(ri.driveState_count);
    m.has_safety = ri.has_safetyState;
    m.safety = static_cast<Safety>(ri.safetyState);
    m.has_operation_mode = ri.has_operationMode;
    m.operation_mode = static_cast<OperationMode>(ri.operationMode);
    m.has_control_mode = ri.has_controlMode;
    m.control_mode = static_cast<ControlMode>(ri.controlMode);
  }

  m.has_connection_info = true;
  m.session = static_cast<Session>(ci.sessionState);
  m.quality = static_cast<Quality>(ci.quality);
  m.has_send_period = ci.has_sendPeriod;
  m.send_period_ms = ci.sendPeriod;
  m.has_receive_multiplier = ci.has_receiveMultiplier;
  m.receive_multiplier = ci.receiveMultiplier;

  m.has_q_measured = true;
  m.has_tau_measured = md.has_measuredTorque;
  m.has_q_commanded = md.has_commandedJointPosition;
  m.has_tau_commanded = md.has_commandedTorque;
  m.has_tau_external = md.has_externalTorque;
  m.has_stamp = md.has_timestamp;
  m.stamp_sec = md.timestamp.sec;
  m.stamp_nanosec = md.timestamp.nanosec;
  if (m.has_stamp && m.stamp_nanosec >= 1'000'000'000u) return Reject::kParseError;

  m.has_ipo = pb.has_ipoData;
  m.has_ipo_q = pb.has_ipoData && pb.ipoData.has_jointPosition;
  m.has_client_command_mode = false;
  m.has_overlay_type = false;
  m.has_tracking_performance = false;
  if (pb.has_ipoData) {
    const auto& ipo = pb.ipoData;
    if ((ipo.has_clientCommandMode &&
         !enum_in(ipo.clientCommandMode, fri_ClientCommandMode_TORQUE)) ||
        (ipo.has_overlayType && !enum_in(ipo.overlayType, fri_OverlayType_CARTESIAN))) {
      return Reject::kBadEnum;
    }
    if (ipo.has_trackingPerformance && !std::isfinite(ipo.trackingPerformance)) {
      return Reject::kNonFinite;
    }
    m.has_client_command_mode = ipo.has_clientCommandMode;
    m.client_command_mode = static_cast<ClientCommandMode>(ipo.clientCommandMode);
    m.has_overlay_type = ipo.has_overlayType;
    m.overlay_type = static_cast<OverlayType>(ipo.overlayType);
    m.has_tracking_performance = ipo.has_trackingPerformance;
    m.tracking_performance = ipo.trackingPerformance;
  }
  return Reject::kNone;
}

Reject decode_command(std::span<const std::uint8_t> bytes, CommandMsg& c,
                      int expected_joints) noexcept {
  if (const Reject r = check_size(bytes); r != Reject::kNone) return r;
  if (expected_joints < 1 || expected_joints > kMaxJoints) return Reject::kWrongJointCount;

  fri_FRICommandMessage pb = fri_FRICommandMessage_init_zero;
  DoubleSink q_sink, tau_sink;
  attach_sink(pb.commandData.jointPosition, q_sink, c.q);
  attach_sink(pb.commandData.jointTorque, tau_sink, c.tau);

  pb_istream_t stream = pb_istream_from_buffer(bytes.data(), bytes.size());
  if (!pb_decode(&stream, fri_FRICommandMessage_fields, &pb)) return reason_from_nanopb(stream);

  if (pb.header.messageIdentifier != kCommandMessageId) return Reject::kWrongIdentifier;
  const bool has_q = pb.has_commandData && pb.commandData.has_jointPosition;
  const bool has_tau = pb.has_commandData && pb.commandData.has_jointTorque;
  if (const Reject r = check_vector(has_q, q_sink, expected_joints); r != Reject::kNone) return r;
  if (const Reject r = check_vector(has_tau, tau_sink, expected_joints); r != Reject::kNone)
    return r;

  c.seq = pb.header.sequenceCounter;
  c.reflected_seq = pb.header.reflectedSequenceCounter;
  c.n_joints = expected_joints;
  c.has_joint_position = has_q;
  c.has_joint_torque = has_tau;
  return Reject::kNone;
}

}  // namespace juggler::fri
