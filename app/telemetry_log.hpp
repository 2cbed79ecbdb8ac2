#pragma once
// Telemetry to disk: the loop pushes rows into a lock-free ring; a writer thread drains it into
// CSV. `plot` turns the CSV into a PNG with gnuplot.
#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "juggler/hal/telemetry.hpp"
#include "juggler/hal/spsc_ring.hpp"

namespace juggler::app {

/// One CSV row: the core's cycle plus what only the simulation knows.
struct LogRow {
  hal::CycleRecord cycle;
  hal::Vec3 ball_true;       ///< true ball centre (m)
  double lateral_true_m;     ///< true horizontal distance from the axis (m)
  double qd_ratio_cmd;       ///< max over joints of |qd_cmd| / limit
  double qd_ratio_measured;  ///< max over joints of |qd| / limit
  std::uint64_t hits;
};

class TelemetryLog {
 public:
  /// Opens DIR/telemetry.csv (creating DIR) and starts the writer. Throws std::runtime_error.
  explicit TelemetryLog(const std::string& dir);
  ~TelemetryLog();
  TelemetryLog(const TelemetryLog&) = delete;
  TelemetryLog& operator=(const TelemetryLog&) = delete;

  /// Producer side. In `lossless` mode (simulation) waits for room instead of dropping.
  void push(const LogRow& row, bool lossless) noexcept;
  /// Stops the writer after it has drained every row; returns rows written.
  std::uint64_t close();
  [[nodiscard]] std::uint64_t dropped() const noexcept { return ring_->dropped(); }
  [[nodiscard]] const std::string& csv_path() const noexcept { return csv_path_; }

 private:
  void drain();

  using Ring = hal::SpscRing<LogRow, 1u << 14>;
  std::unique_ptr<Ring> ring_;
  std::string csv_path_;
  std::FILE* file_ = nullptr;
  std::atomic<bool> stop_{false};
  std::uint64_t written_ = 0;
  std::thread writer_;
};

/// Writes DIR/juggle.png (ball and paddle height, lateral distance from the axis, joint speed as
/// a fraction of its limit, against time) from `csv`, through gnuplot. Throws std::runtime_error
/// with gnuplot's complaint when it fails.
void plot(const std::string& csv, const std::string& png, double paddle_home_z_m);

}  // namespace juggler::app
