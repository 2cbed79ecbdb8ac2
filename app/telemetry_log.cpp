#include "telemetry_log.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace juggler::app {

TelemetryLog::TelemetryLog(const std::string& dir) : ring_(std::make_unique<Ring>()) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create log directory " + dir + ": " + ec.message());
  csv_path_ = (std::filesystem::path(dir) / "telemetry.csv").string();
  file_ = std::fopen(csv_path_.c_str(), "w");
  if (file_ == nullptr) {
    throw std::runtime_error("cannot write " + csv_path_ + ": " + std::strerror(errno));
  }
  std::fputs(
      "t_s,mode,health,ball_x,ball_y,ball_z,est_x,est_y,est_z,est_vz,paddle_x,paddle_y,paddle_z,"
      "lateral_m,hits,qd_ratio_cmd,qd_ratio_measured,limit_flags,l_eff,core_step_ns",
      file_);
  for (int i = 1; i <= 7; ++i) std::fprintf(file_, ",q%d", i);
  for (int i = 1; i <= 7; ++i) std::fprintf(file_, ",q_cmd%d", i);
  std::fputs(",faults,est_impacts,obs_x,obs_y,obs_z", file_);  // obs_*: nan when none arrived
  std::fputc('\n', file_);
  writer_ = std::thread([this] { drain(); });
}

TelemetryLog::~TelemetryLog() {
  if (writer_.joinable()) close();
}

void TelemetryLog::push(const LogRow& row, bool lossless) noexcept {
  while (!ring_->push(row) && lossless) std::this_thread::yield();
}

std::uint64_t TelemetryLog::close() {
  stop_.store(true);
  if (writer_.joinable()) writer_.join();
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
  return written_;
}

void TelemetryLog::drain() {
  LogRow r;
  for (;;) {
    const bool stopping = stop_.load();
    bool any = false;
    while (ring_->pop(r)) {
      any = true;
      const hal::CycleRecord& c = r.cycle;
      // Every float with 12 significant digits, so the command stream can be re-checked from
      // the file (q_cmd against the limits, paddle position against the kinematics).
      std::fprintf(file_,
                   "%.12g,%u,%u,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g,"
                   "%llu,%.12g,%.12g,%u,%.12g,%lld",
                   hal::to_seconds(c.stamp), c.mode, c.health, r.ball_true[0], r.ball_true[1],
                   r.ball_true[2], c.ball_position[0], c.ball_position[1], c.ball_position[2],
                   c.ball_velocity[2], c.paddle_position[0], c.paddle_position[1],
                   c.paddle_position[2], r.lateral_true_m, static_cast<unsigned long long>(r.hits),
                   r.qd_ratio_cmd, r.qd_ratio_measured, c.limit_flags, c.l_effective,
                   static_cast<long long>(c.compute_ns));
      for (int i = 0; i < 7; ++i) std::fprintf(file_, ",%.12g", c.q[static_cast<std::size_t>(i)]);
      for (int i = 0; i < 7; ++i) {
        std::fprintf(file_, ",%.12g", c.q_cmd[static_cast<std::size_t>(i)]);
      }
      std::fprintf(file_, ",%u,%u,%.12g,%.12g,%.12g", c.faults, c.impacts, c.observation[0],
                   c.observation[1], c.observation[2]);
      std::fputc('\n', file_);
      ++written_;
    }
    if (stopping && !any) break;
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

void plot(const std::string& csv, const std::string& png, double paddle_home_z_m) {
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
       << "plot '" << csv << "' every 5 using 1:6 with lines lw 1 title 'ball z (true)', "
       << "'' every 5 using 1:13 with lines lw 1 title 'paddle z', " << paddle_home_z_m
       << " with lines dt 2 lc 'gray' title 'paddle home'\n"
       << "set ylabel 'distance from axis (m)'\n"
       << "plot '" << csv << "' every 5 using 1:14 with lines lw 1 title 'ball lateral (true)'\n"
       << "set ylabel 'joint speed / limit'\n"
       << "set xlabel 'time (s)'\n"
       << "set yrange [0:1.05]\n"
       << "plot '" << csv << "' every 5 using 1:16 with lines lw 1 title 'max commanded', "
       << "'' every 5 using 1:17 with lines lw 1 title 'max measured'\n"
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
