#pragma once
// One control cycle as telemetry sees it, and the sink it leaves the loop through (the HAL's
// telemetry service: the CSV file with `--log`, and in `hil`/`lab` the DDS state topic).
#include <cstdint>
#include <type_traits>

#include "juggler/hal/types.hpp"

namespace juggler::hal {

struct CycleRecord {
  Nanos stamp_ns;               ///< the arm state's time on the HAL clock (ns)
  std::uint32_t seq;            ///< the arm state's sequence counter
  std::uint8_t mode;            ///< juggler::core::Mode (the CSV writes its name)
  std::uint8_t health;          ///< juggler::core::EstimatorHealth (the CSV writes its name)
  std::uint8_t limit_flags;     ///< juggler::core::LimitFlags of this command
  std::uint8_t observations;    ///< ball observations received this cycle
  std::uint8_t operation_mode;  ///< hal::OperationMode the state reported (the CSV writes its name)
  Vec7 q_rad;                   ///< measured joints (rad)
  Vec7 q_cmd_rad;               ///< commanded joints (rad)
  Vec7 qd_cmd_rad_s;            ///< commanded joint velocity (rad/s)
  Vec3 paddle_position_m;       ///< paddle centre at the measured joints (m)
  Vec3 paddle_normal;
  Vec3 ball_position_m;     ///< estimate at `stamp_ns` (m); meaningless while health is kNoTrack
  Vec3 ball_velocity_mps;   ///< estimate at `stamp_ns` (m/s); zero while health is kNoTrack
  Vec3 observation_m;       ///< newest ball observation received this cycle (m); NaN if none
  Vec<5> task;              ///< the law's paddle twist (m/s, rad/s)
  double l_effective;       ///< the law's mirror gain l used this cycle (m/s; the paper's name)
  std::int64_t compute_ns;  ///< wall time of estimator + law + IK + limits + supervisor
  std::uint32_t impacts;    ///< impacts the estimator predicted so far
  std::uint32_t faults;     ///< latched fault bits
  double restitution;       ///< the estimator's ball restitution (online estimate or prior)
  double ball_radius_m;     ///< the estimator's ball radius (m; online estimate or prior)
  // The loop's timing on the HAL clock (monotonic outside simulation, so 0 in `sim`), from the
  // state's arrival (`ArmState::receive_ns`); -1 when its arrival is unknown (ns).
  std::int64_t wake_ns;    ///< arrival to `Arm::await_state`'s return (the wake-up latency)
  std::int64_t busy_ns;    ///< `await_state`'s return to the `send` call (ball poll + core step)
  std::int64_t answer_ns;  ///< arrival to `send`'s return (the answer's age as it left)
};
static_assert(std::is_trivially_copyable_v<CycleRecord>);

/// Where cycles go. `record` is called from the loop thread once per cycle, `noexcept`; it must
/// not block or allocate (push into a lock-free ring such as `SpscRing` and drain elsewhere).
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void record(const CycleRecord& cycle) noexcept = 0;
};

}  // namespace juggler::hal
