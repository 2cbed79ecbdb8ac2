#pragma once
// The hardware abstraction layer: what the control core needs from the world.
//
// Loop calls (`await_state`, `send`, `poll`, `now`, `record`) are `noexcept`, never block past
// their deadline, never allocate and return a status. Lifecycle calls (`configure`, `activate`,
// `deactivate`) run outside the loop and may allocate, block and throw.
#include <cstddef>
#include <span>

#include "juggler/hal/types.hpp"

namespace juggler::hal {

/// Lifecycle shared by every backend, after ros2_control: `configure` brings communication up
/// (read only), `activate` allows commands, `deactivate` stops them. Called from the main thread
/// only. May allocate, block and throw `std::runtime_error` with a message for the operator.
class Lifecycle {
 public:
  virtual ~Lifecycle() = default;
  virtual void configure() {}
  virtual void activate() {}
  virtual void deactivate() {}
};

/// The HAL clock: monotonic, in nanoseconds. In `sim` it is simulated time advanced by the arm.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time (ns). Any thread; never blocks or allocates.
  [[nodiscard]] virtual Nanos now() const noexcept = 0;
};

/// The arm, in joint-position mode. It paces the control loop: one state in, one command out.
class Arm : public Lifecycle {
 public:
  /// Waits for the next state message and writes it to `out`.
  /// Loop thread only. Blocks until a state arrives or the HAL clock passes `deadline_ns`;
  /// never allocates. Returns `kOk` with `out` filled, `kTimeout` with `out` unchanged,
  /// `kShutdown` once the backend has ended, `kError` on a transport fault.
  [[nodiscard]] virtual Status await_state(ArmState& out, Nanos deadline_ns) noexcept = 0;

  /// Sends the answer to the last state. `cmd.reflected_seq` must echo that state's `seq`.
  /// Loop thread only. Never blocks or allocates. Returns `kOk` when handed to the transport,
  /// `kRejected` when the robot's session does not take commands, `kError` on a transport fault.
  [[nodiscard]] virtual Status send(const ArmCommand& cmd) noexcept = 0;

  /// Send period the robot paces the loop with (ns). Fixed after `configure`.
  [[nodiscard]] virtual Nanos period() const noexcept = 0;
};

/// A ball tracker that delivers timestamped observations at its own rate.
class BallSource : public Lifecycle {
 public:
  /// Moves the observations received since the last call into `out`, oldest first, and returns
  /// how many were written (0 when none arrived; at most `out.size()`; surplus stays queued).
  /// Loop thread only. Never blocks or allocates. A negative return means a transport fault.
  [[nodiscard]] virtual int poll(std::span<BallObservation> out) noexcept = 0;
};

}  // namespace juggler::hal
