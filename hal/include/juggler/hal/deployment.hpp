#pragma once
// A deployment: the HAL objects one backend builds for a run (an arm, a ball source, a clock), and
// in simulation only a view of the world's ground truth for scoring. Each backend's factory
// returns one (sim_backend for `sim`; drivers for `hil` and `lab`); the composition root drives
// its lifecycle and never names the backend type.
#include <cstdint>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "juggler/hal/interfaces.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::hal {

/// What really happened in a simulated world at the last state the arm handed out. World frame =
/// the robot base frame.
struct GroundTruth {
  Nanos stamp_ns;          ///< the plant's time (ns), equal to that state's `stamp_ns`
  Vec3 ball_position_m;    ///< true ball centre (m)
  Vec3 ball_velocity_mps;  ///< (m/s)
  std::uint64_t hits;      ///< ball-paddle impacts so far (contact onsets, one per bounce)
  Vec7 qd_measured_rad_s;  ///< the plant's joint velocity (rad/s)
  bool in_contact;         ///< the ball touches the paddle now
};
static_assert(std::is_trivially_copyable_v<GroundTruth>);

/// The simulated world's truth, for scoring and telemetry; never an input of the control core.
class GroundTruthView {
 public:
  virtual ~GroundTruthView() = default;
  /// Writes the truth at the last state `Arm::await_state` returned. Loop thread only (the
  /// simulation is lock-step, so between two `await_state` calls the world stands still); never
  /// blocks or allocates.
  virtual void read(GroundTruth& out) const noexcept = 0;
};

/// One cycle as it leaves the loop: the core's record and, in simulation, the world's truth at
/// that state.
struct TelemetryRow {
  CycleRecord cycle;
  GroundTruth truth;  ///< valid when `has_truth`
  bool has_truth;
  /// The HAL clock when the run began (ns): `cycle.stamp_ns - run_start_ns` is the time into the
  /// run, the origin the summary's times share (the CSV's `t_s`).
  Nanos run_start_ns;
};
static_assert(std::is_trivially_copyable_v<TelemetryRow>);

/// A consumer of telemetry (CSV writer, DDS state publisher, flight recorder ...). The
/// composition root's telemetry sink pushes each cycle into a lock-free ring; an ordinary thread
/// drains it and hands every row to each consumer in turn. Both calls run on that drain thread
/// only, never on the loop; they may block and allocate, but should keep up with the loop's rate
/// (in real time a consumer that falls behind makes the ring drop rows, counted).
class TelemetryConsumer {
 public:
  virtual ~TelemetryConsumer() = default;
  /// One cycle, oldest first.
  virtual void consume(const TelemetryRow& row) = 0;
  /// After the last row of the run.
  virtual void finish() {}
};

/// One backend's HAL objects for one run. Owns them; they live as long as the deployment.
/// The composition root calls `configure`, then `activate`, on `arm()` and `ball()`, runs the loop,
/// then `deactivate`s both. Built on the main thread; not copyable.
class Deployment {
 public:
  Deployment() = default;
  virtual ~Deployment() = default;
  Deployment(const Deployment&) = delete;
  Deployment& operator=(const Deployment&) = delete;

  /// The backend's name as the config writes it (`sim`, `hil`, `lab`); messages start with it.
  [[nodiscard]] virtual std::string_view backend() const noexcept = 0;
  [[nodiscard]] virtual Arm& arm() noexcept = 0;
  [[nodiscard]] virtual BallSource& ball() noexcept = 0;
  [[nodiscard]] virtual const Clock& clock() const noexcept = 0;

  /// The world's truth, in simulation only; nullptr for a real or emulated arm (the composition
  /// root then scores from the estimate and says so).
  [[nodiscard]] virtual const GroundTruthView* ground_truth() const noexcept { return nullptr; }

  /// True when the clock is simulated and advanced by the arm (lock-step): the loop may then wait
  /// for the telemetry writer without disturbing the run, so telemetry is lossless. False for
  /// real time, where telemetry never blocks the loop and drops are counted.
  [[nodiscard]] virtual bool simulated_time() const noexcept { return false; }

  /// Telemetry consumers the backend adds (a DDS state publisher, say); called from the drain
  /// thread. They live as long as the deployment. Called once, on the main thread, in the
  /// configure step after the arm and the ball source (before `activate`): it may open what
  /// they need, allocate, block briefly and throw (reported as the backend's configure failure).
  [[nodiscard]] virtual std::vector<TelemetryConsumer*> telemetry_consumers() { return {}; }

  /// The backend's own figures for the run summary (name, value), e.g. the FRI round trip or
  /// rejected datagrams by reason. Main thread, after `deactivate`; may allocate.
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> statistics() const {
    return {};
  }

  /// One line per backend fault that needs more than its counter's name for the operator (the
  /// two periods of a send-period mismatch, why a simulated plant ended the session), each
  /// starting with the backend's name, printed when a run stops on a fault. Main thread, after
  /// `deactivate`; may allocate.
  [[nodiscard]] virtual std::vector<std::string> fault_lines() const { return {}; }
  /// Where the ball comes from, for the operator (a run that never saw a ball names it): the
  /// transport and its address (topic, domain, interface; CAN interface). Main thread; may
  /// allocate.
  [[nodiscard]] virtual std::string ball_source_description() const { return "the ball source"; }
};

}  // namespace juggler::hal
