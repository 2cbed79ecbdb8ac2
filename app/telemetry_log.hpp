#pragma once
// Telemetry to disk: a consumer on the telemetry drain thread writes one CSV row per cycle.
// `plot` turns the CSV into a PNG with gnuplot.
#include <cstdint>
#include <cstdio>
#include <string>

#include "juggler/core/robot_model.hpp"
#include "juggler/hal/deployment.hpp"
#include "metrics.hpp"

namespace juggler::app {

/// The telemetry CSV's columns (the README's "telemetry.csv" table), written to any file: the
/// header and one row per cycle, each without its line end so a writer may add columns. Keeps the
/// state the measured joint speed needs (rows must come oldest first). Not for the loop thread.
class TelemetryCsv {
 public:
  /// `monotonic_stamp`: the HAL clock is the machine's monotonic clock, so its stamp gets the
  /// `stamp_s` column.
  TelemetryCsv(const core::RobotModel& model, double axis_x_m, double axis_y_m, double period_s,
               bool monotonic_stamp);
  void write_header(std::FILE* file) const;
  void write_row(std::FILE* file, const hal::TelemetryRow& row);
  /// True once a row carried the world's truth.
  [[nodiscard]] bool had_truth() const noexcept { return had_truth_; }

 private:
  [[nodiscard]] double max_ratio(const hal::Vec7& qd) const noexcept;

  core::RobotModel model_;
  double axis_x_m_, axis_y_m_;
  bool monotonic_stamp_;
  bool had_truth_ = false;
  StampedJointSpeed joint_speed_;  // the measured joints' speed without ground truth
};

/// DIR/telemetry.csv, one row per cycle; every column is in the README's "telemetry.csv" table.
/// `t_s` is the time into the run (the summary's origin) in every deployment; with a monotonic
/// stamp (`hil`, `lab`) a second column, `stamp_s`, holds the state's stamp on the machine's
/// CLOCK_MONOTONIC. `mode` and `health` are names (core::to_string). Absent values are `nan`: the
/// `ball_*` columns without ground truth, the `est_*` columns (and `lateral_m` without ground
/// truth) while the estimator has no track (health NO_TRACK), the `obs_*` columns in a cycle
/// without an observation. `lateral_m` is the true ball's distance from the axis in simulation and
/// the estimate's otherwise; `hits` counts the plant's contacts in simulation and the estimator's
/// predicted impacts otherwise; `qd_ratio_measured` is the plant's joint speed in simulation and
/// the finite difference of the measured joints otherwise.
class TelemetryLog final : public hal::TelemetryConsumer {
 public:
  /// Opens DIR/telemetry.csv (creating DIR) and writes the header. `axis_x_m`, `axis_y_m`: the
  /// juggling axis; `period_s`: the arm's period; `monotonic_stamp`: the HAL clock is the
  /// machine's monotonic clock (not simulated time), so its stamp gets the `stamp_s` column.
  /// Throws std::runtime_error.
  TelemetryLog(const std::string& dir, const core::RobotModel& model, double axis_x_m,
               double axis_y_m, double period_s, bool monotonic_stamp);
  ~TelemetryLog() override;
  TelemetryLog(const TelemetryLog&) = delete;
  TelemetryLog& operator=(const TelemetryLog&) = delete;

  /// Drain thread.
  void consume(const hal::TelemetryRow& row) override;
  /// Drain thread: flushes and closes the file.
  void finish() override;

  /// Rows written (read after the pipeline stopped).
  [[nodiscard]] std::uint64_t rows() const noexcept { return written_; }
  /// True when the rows carried the world's truth.
  [[nodiscard]] bool had_truth() const noexcept { return csv_.had_truth(); }
  [[nodiscard]] const std::string& csv_path() const noexcept { return csv_path_; }

 private:
  TelemetryCsv csv_;
  std::string csv_path_;
  std::FILE* file_ = nullptr;
  std::uint64_t written_ = 0;
};

/// Writes DIR/juggle.png (ball and paddle height, lateral distance from the axis, joint speed as
/// a fraction of its limit, against time) from `csv`, through gnuplot. `truth`: the CSV has the
/// true ball (else the plot shows the estimate). Throws std::runtime_error with gnuplot's
/// complaint when it fails.
void plot(const std::string& csv, const std::string& png, double paddle_home_z_m,
          bool truth = true);

}  // namespace juggler::app
