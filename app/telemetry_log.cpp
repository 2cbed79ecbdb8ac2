#include "telemetry_log.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "juggler/core/estimator.hpp"
#include "juggler/core/supervisor.hpp"

namespace juggler::app {

TelemetryCsv::TelemetryCsv(const core::RobotModel& model, double axis_x_m, double axis_y_m,
                           double period_s, bool monotonic_stamp)
    : model_(model),
      axis_x_m_(axis_x_m),
      axis_y_m_(axis_y_m),
      monotonic_stamp_(monotonic_stamp),
      joint_speed_(period_s) {}

void TelemetryCsv::write_header(std::FILE* file) const {
  std::fputs(monotonic_stamp_ ? "t_s,stamp_s," : "t_s,", file);
  std::fputs(
      "mode,health,ball_x,ball_y,ball_z,est_x,est_y,est_z,est_vz,paddle_x,paddle_y,paddle_z,"
      "lateral_m,hits,qd_ratio_cmd,qd_ratio_measured,limit_flags,l_eff,core_step_ns",
      file);
  for (int i = 1; i <= 7; ++i) std::fprintf(file, ",q%d", i);
  for (int i = 1; i <= 7; ++i) std::fprintf(file, ",q_cmd%d", i);
  std::fputs(",faults,est_impacts,obs_x,obs_y,obs_z", file);  // obs_*: nan when none arrived
  std::fputs(",est_restitution,est_ball_radius_m", file);
  std::fputs(",operation_mode", file);
}

double TelemetryCsv::max_ratio(const hal::Vec7& qd) const noexcept {
  double r = 0.0;
  for (std::size_t i = 0; i < model_.joints.size(); ++i) {
    r = std::max(r, std::abs(qd[i]) / model_.joints[i].qd_max_rad_s);
  }
  return r;
}

void TelemetryCsv::write_row(std::FILE* file, const hal::TelemetryRow& r) {
  const hal::CycleRecord& c = r.cycle;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  hal::Vec3 ball_true{{nan, nan, nan}};
  // Without a track the estimator's output is a placeholder (zero, or one raw observation): no
  // estimate, written as nan like every other absent value.
  const bool estimate = c.health != static_cast<std::uint8_t>(core::EstimatorHealth::kNoTrack);
  const hal::Vec3 est = estimate ? c.ball_position_m : hal::Vec3{{nan, nan, nan}};
  const double est_vz = estimate ? c.ball_velocity_mps[2] : nan;
  double lateral_m = std::hypot(est[0] - axis_x_m_, est[1] - axis_y_m_);
  std::uint64_t hits = c.impacts;
  hal::Vec7 qd_measured = hal::Vec7::zero();
  if (r.has_truth) {
    had_truth_ = true;
    ball_true = r.truth.ball_position_m;
    lateral_m = std::hypot(ball_true[0] - axis_x_m_, ball_true[1] - axis_y_m_);
    hits = r.truth.hits;
    qd_measured = r.truth.qd_measured_rad_s;
  } else {
    qd_measured.map() = joint_speed_.update(c.stamp_ns, c.q_rad.map());
  }
  const double qd_ratio_cmd = max_ratio(c.qd_cmd_rad_s);
  const double qd_ratio_measured = max_ratio(qd_measured);
  // Every float with 12 significant digits, so the command stream can be re-checked from the
  // file (q_cmd against the limits, paddle position against the kinematics).
  std::fprintf(file, "%.12g,", hal::to_seconds(c.stamp_ns - r.run_start_ns));
  if (monotonic_stamp_) std::fprintf(file, "%.12g,", hal::to_seconds(c.stamp_ns));
  std::fprintf(file,
               "%s,%s,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,"
               "%llu,%.12g,%.12g,%u,%.12g,%lld",
               core::to_string(static_cast<core::Mode>(c.mode)),
               core::to_string(static_cast<core::EstimatorHealth>(c.health)), ball_true[0],
               ball_true[1], ball_true[2], est[0], est[1], est[2], est_vz, c.paddle_position_m[0],
               c.paddle_position_m[1], c.paddle_position_m[2], lateral_m,
               static_cast<unsigned long long>(hits), qd_ratio_cmd, qd_ratio_measured,
               c.limit_flags, c.l_effective, static_cast<long long>(c.compute_ns));
  for (int i = 0; i < 7; ++i) std::fprintf(file, ",%.12g", c.q_rad[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 7; ++i)
    std::fprintf(file, ",%.12g", c.q_cmd_rad[static_cast<std::size_t>(i)]);
  std::fprintf(file, ",%u,%u,%.12g,%.12g,%.12g", c.faults, c.impacts, c.observation_m[0],
               c.observation_m[1], c.observation_m[2]);
  std::fprintf(file, ",%.12g,%.12g", c.restitution, c.ball_radius_m);
  std::fprintf(file, ",%s", hal::to_string(static_cast<hal::OperationMode>(c.operation_mode)));
}

TelemetryLog::TelemetryLog(const std::string& dir, const core::RobotModel& model, double axis_x_m,
                           double axis_y_m, double period_s, bool monotonic_stamp)
    : csv_(model, axis_x_m, axis_y_m, period_s, monotonic_stamp) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create log directory " + dir + ": " + ec.message());
  csv_path_ = (std::filesystem::path(dir) / "telemetry.csv").string();
  file_ = std::fopen(csv_path_.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot write " + csv_path_ + ": " + std::strerror(errno));
  }
  csv_.write_header(file_);
  std::fputc('\n', file_);
}

TelemetryLog::~TelemetryLog() {
  if (file_ != nullptr) std::fclose(file_);
}

void TelemetryLog::consume(const hal::TelemetryRow& r) {
  if (file_ == nullptr) return;
  csv_.write_row(file_, r);
  std::fputc('\n', file_);
  ++written_;
}

void TelemetryLog::finish() {
  if (file_ == nullptr) return;
  const bool ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok) throw std::runtime_error("cannot write " + csv_path_ + ": " + std::strerror(errno));
}

void plot(const std::string& csv, const std::string& png, double paddle_home_z_m, bool truth) {
  const std::string script = png + ".gp";
  {
    std::ofstream gp(script);
    gp << "set terminal pngcairo size 1400,1000 font ',10'\n"
       << "set output '" << png << "'\n"
       << "set datafile separator ','\n"
       << "set key autotitle columnhead top right\n"
       << "set multiplot layout 3,1 title 'juggler: " << csv << "'\n"
       << "set grid\n"
       << "set ylabel 'height (m)'\n"
       // Columns by name: `stamp_s` (hil, lab) shifts the positions.
       << "plot '" << csv << "' every 5 using 't_s':'" << (truth ? "ball_z" : "est_z")
       << "' with lines lw 1 title '" << (truth ? "ball z (true)" : "ball z (estimate)") << "', "
       << "'' every 5 using 't_s':'paddle_z' with lines lw 1 title 'paddle z', " << paddle_home_z_m
       << " with lines dt 2 lc 'gray' title 'paddle home'\n"
       << "set ylabel 'distance from axis (m)'\n"
       << "plot '" << csv
       << "' every 5 using 't_s':'lateral_m' with lines lw 1 title 'ball lateral "
       << (truth ? "(true)" : "(estimate)") << "'\n"
       << "set ylabel 'joint speed / limit'\n"
       << "set xlabel 'time (s)'\n"
       << "set yrange [0:1.05]\n"
       << "plot '" << csv
       << "' every 5 using 't_s':'qd_ratio_cmd' with lines lw 1 title 'max commanded', "
       << "'' every 5 using 't_s':'qd_ratio_measured' with lines lw 1 title 'max measured'\n"
       << "unset multiplot\n";
  }
  const std::string err = png + ".gnuplot.log";
  const std::string cmd = "gnuplot '" + script + "' 2> '" + err + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::ifstream in(err);
    std::string first;
    std::getline(in, first);
    throw std::runtime_error("gnuplot failed (" + cmd + "): " + first);
  }
  std::filesystem::remove(err);
}

}  // namespace juggler::app
