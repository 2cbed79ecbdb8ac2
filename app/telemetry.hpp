#pragma once
// How telemetry leaves the control loop, in every deployment: the executive calls the sink once
// per cycle; the sink adds the deployment's ground truth (simulation only) and pushes the row into
// a lock-free ring; an ordinary thread drains the ring into a list of consumers (the CSV writer,
// the deployment's own: in hil and lab the DDS state publisher).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "juggler/hal/deployment.hpp"
#include "juggler/hal/spsc_ring.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::app {

enum class TelemetryMode : std::uint8_t {
  kLossless,     ///< the loop waits for room (simulated time: waiting changes nothing)
  kDropWhenFull  ///< the loop never waits; a row that finds the ring full is dropped and counted
};

class TelemetryPipeline final : public hal::TelemetrySink {
 public:
  /// Rows the ring holds: about 8 s at 1 kHz.
  static constexpr std::size_t kCapacity = std::size_t{1} << 13;

  /// `truth` (may be null) is read by `record` on the loop thread; it must outlive the pipeline.
  /// Start-up only: allocates the ring.
  TelemetryPipeline(const hal::GroundTruthView* truth, TelemetryMode mode);
  ~TelemetryPipeline() override;
  TelemetryPipeline(const TelemetryPipeline&) = delete;
  TelemetryPipeline& operator=(const TelemetryPipeline&) = delete;

  /// Adds a consumer, called from the drain thread in the order added. Before `start` only; the
  /// consumer must outlive the pipeline's `stop`.
  void add(hal::TelemetryConsumer& consumer);
  /// Starts the drain thread. Main thread.
  void start();
  /// Hands every row still in the ring to the consumers, calls their `finish`, joins the thread.
  /// Main thread; idempotent.
  void stop();

  /// The HAL clock when the run began, stamped on every row after it
  /// (`TelemetryRow::run_start_ns`). Loop thread, before the cycles it applies to. A first row
  /// whose state is older (a real arm's first state was sent, or arrived, before the loop began:
  /// the FRI client waits for it in activate()) moves the start back to that state, so no row has a
  /// negative time.
  void set_run_start(hal::Nanos run_start) noexcept {
    run_start_ = run_start;
    first_row_ = true;
  }
  /// The run's start as the rows have it (loop thread).
  [[nodiscard]] hal::Nanos run_start() const noexcept { return run_start_; }

  /// Loop thread only; never allocates. Lossless: waits (yielding) while the ring is full. Drop
  /// when full: returns at once, counting the drop.
  void record(const hal::CycleRecord& cycle) noexcept override;

  [[nodiscard]] std::uint64_t recorded() const noexcept {
    return recorded_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t dropped() const noexcept { return ring_->dropped(); }
  /// Rows handed to the consumers (each row to all of them).
  [[nodiscard]] std::uint64_t delivered() const noexcept { return delivered_.load(); }
  [[nodiscard]] TelemetryMode mode() const noexcept { return mode_; }
  /// The first exception a consumer threw ("" if none); that consumer gets no further rows.
  [[nodiscard]] std::string consumer_error() const;

 private:
  void drain();
  void deliver(const hal::TelemetryRow& row);

  using Ring = hal::SpscRing<hal::TelemetryRow, kCapacity>;
  std::unique_ptr<Ring> ring_;
  const hal::GroundTruthView* truth_;
  TelemetryMode mode_;
  hal::Nanos run_start_ = 0;  // loop thread only
  bool first_row_ = false;    // loop thread only
  std::vector<hal::TelemetryConsumer*> consumers_;
  std::vector<bool> failed_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> recorded_{0};
  std::atomic<std::uint64_t> delivered_{0};
  mutable std::mutex error_mutex_;
  std::string error_;
  std::thread drainer_;
};

}  // namespace juggler::app
