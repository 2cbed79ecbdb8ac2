#pragma once
// The flight recorder: the loop's last N cycles in a fixed ring, filled by the loop thread without
// allocating, and dumped to a CSV file by a thread of its own on a fault, on STOP and on SIGUSR1.
// The loop never waits for a dump (README, "The flight recorder").
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "juggler/core/robot_model.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/hal/spsc_ring.hpp"

namespace juggler::app {

/// One loop cycle as the recorder keeps it.
struct FlightRow {
  hal::TelemetryRow row;     ///< the telemetry's row (a silent cycle: see FlightRecorder::record)
  std::uint64_t cycle;       ///< loop cycles since activation, from 0
  std::uint32_t new_faults;  ///< fault bits first latched in this cycle
  bool arrived;              ///< a state arrived (false: the arm was silent this cycle)
};
static_assert(std::is_trivially_copyable_v<FlightRow>);

enum class DumpTrigger : std::uint8_t { kFault, kStop, kSignal };
[[nodiscard]] const char* to_string(DumpTrigger t) noexcept;

class FlightRecorder {
 public:
  /// Triggers queued for the dump thread; one finding the queue full is counted and not dumped.
  static constexpr std::size_t kTriggerQueue = 16;

  /// Start-up: allocates and touches the ring (2 x `cycles` rows) and the dump buffer (`cycles`
  /// rows), creates `dir` and starts the dump thread. `period_s`, `monotonic_stamp` and the rest
  /// as TelemetryCsv takes them. Throws std::runtime_error (one line) when `dir` cannot be made.
  FlightRecorder(std::size_t cycles, const std::string& dir, const core::RobotModel& model,
                 double axis_x_m, double axis_y_m, double period_s, bool monotonic_stamp);
  ~FlightRecorder();
  FlightRecorder(const FlightRecorder&) = delete;
  FlightRecorder& operator=(const FlightRecorder&) = delete;

  /// Loop thread, once per loop cycle; never blocks or allocates. Appends the cycle (`arrived`:
  /// a state arrived and `row` is its record; else the arm was silent: `row` carries the mode
  /// and faults after the cycle, and the HAL clock's time as its stamp). Then triggers a dump:
  /// for fault bits not latched before (kFault), on entering STOP (kStop), or when SIGUSR1 came
  /// since the last cycle (kSignal); at most one trigger per cycle, in that order.
  void record(const hal::TelemetryRow& row, bool arrived) noexcept;

  /// Main thread, after the loop's last `record`: writes every queued dump, joins the thread.
  /// Idempotent.
  void stop();

  /// The file the summary names (`flight_recorder_file`): the first fault's dump, else the
  /// last one; "" when none was written. After `stop`.
  [[nodiscard]] std::string file() const;
  [[nodiscard]] std::size_t cycles() const noexcept { return cycles_; }
  [[nodiscard]] std::uint64_t dumps() const noexcept { return dumps_.load(); }
  [[nodiscard]] std::uint64_t dump_failures() const noexcept { return failures_.load(); }
  [[nodiscard]] std::uint64_t triggers() const noexcept { return triggers_total_; }
  [[nodiscard]] std::uint64_t triggers_dropped() const noexcept { return triggers_.dropped(); }
  /// Rows of a dump's window overwritten before the dump thread copied them (it fell `cycles`
  /// cycles behind the loop); left out of the file.
  [[nodiscard]] std::uint64_t rows_lost() const noexcept { return rows_lost_.load(); }

 private:
  struct Trigger {
    std::uint64_t cycle;   ///< the cycle that triggered, the dump's last row
    std::uint32_t faults;  ///< the new fault bits (kFault)
    DumpTrigger kind;
  };
  void run();
  void dump(const Trigger& t);

  std::size_t cycles_;    // rows per dump
  std::size_t capacity_;  // ring rows: 2 x cycles_, so a window outlives a dump being written
  std::string dir_;
  core::RobotModel model_;
  double axis_x_m_, axis_y_m_, period_s_;
  bool monotonic_stamp_;
  std::unique_ptr<FlightRow[]> ring_;      // written by the loop only
  std::unique_ptr<FlightRow[]> snapshot_;  // the dump thread's copy of one window
  std::atomic<std::uint64_t> head_{0};     // rows written (release: after the row)
  hal::SpscRing<Trigger, kTriggerQueue> triggers_;
  // Loop thread only.
  std::uint32_t faults_seen_ = 0;
  bool stop_seen_ = false;
  int signals_seen_ = 0;
  std::uint64_t triggers_total_ = 0;
  // Dump thread.
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> dumps_{0}, failures_{0}, rows_lost_{0};
  mutable std::mutex file_mutex_;
  std::string file_, fault_file_;
  std::thread thread_;
};

/// While alive, SIGUSR1 is counted (from zero) instead of ending the process; the flight
/// recorder dumps on it. Afterwards it is ignored (a run's end must not die of one). One at a
/// time per process.
class DumpSignalScope {
 public:
  DumpSignalScope();
  ~DumpSignalScope();
  DumpSignalScope(const DumpSignalScope&) = delete;
  DumpSignalScope& operator=(const DumpSignalScope&) = delete;
  /// SIGUSR1s received since the scope began (async-signal-safe counter).
  [[nodiscard]] static int count() noexcept;
};

}  // namespace juggler::app
