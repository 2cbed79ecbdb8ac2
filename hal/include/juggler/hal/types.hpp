#pragma once
// Plain data types that cross the hardware abstraction layer.
//
// Every type here is trivially copyable (checked below) so that backends may copy it into a
// lock-free ring or a wire buffer with memcpy, and holds only fixed-size storage.
#include <cstdint>
#include <type_traits>

#include "juggler/hal/vec.hpp"

namespace juggler::hal {

/// Monotonic nanoseconds on the HAL clock (`Clock::now`). In `sim` this is simulated time.
using Nanos = std::int64_t;

inline constexpr Nanos kNanosPerSecond = 1'000'000'000;
[[nodiscard]] constexpr double to_seconds(Nanos t) noexcept {
  return static_cast<double>(t) * 1e-9;
}
[[nodiscard]] constexpr Nanos to_nanos(double seconds) noexcept {
  return static_cast<Nanos>(seconds * 1e9 + (seconds >= 0 ? 0.5 : -0.5));
}
/// A duration (ns) in milliseconds and in microseconds, for reports and summaries.
[[nodiscard]] constexpr double to_millis(Nanos t) noexcept { return static_cast<double>(t) * 1e-6; }
[[nodiscard]] constexpr double to_micros(Nanos t) noexcept { return static_cast<double>(t) * 1e-3; }

/// Result of a HAL call made inside the control loop.
enum class Status : std::uint8_t {
  kOk,        ///< the call did what it says
  kTimeout,   ///< the deadline passed first; outputs are unchanged
  kRejected,  ///< the backend refused the input (e.g. a command outside its session)
  kError,     ///< the backend failed; the supervisor decides the reaction
  kShutdown,  ///< the backend has ended (end of simulation, robot session disposed)
};

/// The robot controller's session with this client, as in KUKA's FRI.
/// Commands take effect only in `kCommandingActive`.
enum class SessionState : std::uint8_t {
  kIdle,
  kMonitoringWait,
  kMonitoringReady,
  kCommandingWait,
  kCommandingActive,
};

/// The robot's view of the link quality (from answer latency, jitter and loss).
enum class ConnectionQuality : std::uint8_t { kPoor, kFair, kGood, kExcellent };

/// The robot's own safety state; anything but `kNormal` means the drives will not follow.
enum class SafetyState : std::uint8_t { kNormal, kSafetyStop, kEmergencyStop };

/// The controller's operation mode (KUKA's T1, T2, AUT; FRI's `operationMode`). T1 and T2 are
/// the test modes, in which the controller caps the speed; `kUnknown`: not reported.
enum class OperationMode : std::uint8_t { kUnknown, kT1, kT2, kAutomatic };

/// "T1", "T2", "AUT" or "unknown".
[[nodiscard]] constexpr const char* to_string(OperationMode m) noexcept {
  switch (m) {
    case OperationMode::kT1: return "T1";
    case OperationMode::kT2: return "T2";
    case OperationMode::kAutomatic: return "AUT";
    case OperationMode::kUnknown: break;
  }
  return "unknown";
}

/// One state message from the arm. Positions in rad, torques in N m, joint order A1..A7.
struct ArmState {
  Nanos stamp_ns;     ///< HAL-clock time the state was sampled
  std::uint32_t seq;  ///< the robot's sequence counter; echo it in `ArmCommand`
  /// HAL-clock time the state arrived on this machine (FRI: the kernel's receive stamp), for the
  /// loop's timing only; `stamp_ns` in simulation; 0: unknown. (ns)
  Nanos receive_ns;
  Vec7 q_rad;            ///< measured joint positions (rad)
  Vec7 tau_measured_Nm;  ///< measured joint torques (N m)
  Vec7 tau_external_Nm;  ///< estimated external torques (N m)
  Vec7 q_commanded_rad;  ///< the robot interpolator's commanded positions (rad)
  /// The interpolator's commanded positions one robot period before `q_commanded_rad`: equal
  /// to them when the robot held over that period (it applied no answer: a lost or late one, or
  /// none sent). With `q_commanded_rad`, what the robot did: the history the next command is
  /// judged against (docs/command-limits.md, "The wire"). (rad)
  Vec7 q_commanded_prev_rad;
  SessionState session;
  ConnectionQuality quality;
  SafetyState safety;
  OperationMode operation_mode;  ///< as the controller reports it (sim: kAutomatic)
};

/// One joint-position command, the answer to one `ArmState`.
struct ArmCommand {
  std::uint32_t reflected_seq;  ///< `ArmState::seq` of the state this answers
  Vec7 q_rad;                   ///< commanded joint positions (rad)
};

/// One ball position measured by a tracker, in the robot base frame (m).
struct BallObservation {
  Nanos capture_stamp_ns;  ///< HAL-clock time the measurement was taken (not when it arrived)
  std::uint32_t seq;       ///< the tracker's sample counter; gaps mean lost samples
  Vec3 position_m;         ///< ball centre in the robot base frame (m)
  float sigma_m;           ///< one-sigma position noise per axis (m), as the tracker reports it
};

static_assert(std::is_trivially_copyable_v<ArmState>);
static_assert(std::is_trivially_copyable_v<ArmCommand>);
static_assert(std::is_trivially_copyable_v<BallObservation>);

}  // namespace juggler::hal
