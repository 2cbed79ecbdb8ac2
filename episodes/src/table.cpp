#include "juggler/episodes/table.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/common/csv.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/common/files.hpp"
#include "juggler/episodes/fmt.hpp"
#include "metrics.hpp"

namespace juggler::episodes {
namespace {

// Column order of the table: episode parameters by their config key, in draw order.
const std::vector<std::pair<std::string, std::string>>& parameter_columns() {
  static const std::vector<std::pair<std::string, std::string>> columns = {
      {"robot", "robot.model"},
      {"start_position", "sim.ball.start_position"},
      {"start_velocity", "sim.ball.start_velocity"},
      {"ball_mass_kg", "sim.ball.mass_kg"},
      {"ball_radius_m", "sim.ball.radius_m"},
      {"restitution", "sim.ball.restitution"},
      {"drag_coefficient", "sim.ball.drag_coefficient"},
      {"camera_rate_hz", "sim.camera.rate_hz"},
      {"camera_latency_s", "sim.camera.latency_s"},
      {"camera_noise_m", "sim.camera.noise_m"},
      {"camera_dropout", "sim.camera.dropout_probability"},
  };
  return columns;
}

const char* const kResultColumns =
    "exit,success,end_reason,sim_time_s,time_to_end_s,hits,lateral_rms_m,apex_mean_m,apex_error_m,"
    "restitution_estimate";

}  // namespace

EpisodeResult read_episode_result(const Episode& e, int exit_status,
                                  const std::string& summary_file, double target_apex_m) {
  EpisodeResult r;
  r.episode = e;
  r.exit_status = exit_status;
  // No summary, or one that cannot be read (a crashed write): an error row.
  std::optional<app::Summary> sum;
  try {
    sum = app::summary_from_json(common::read_text(summary_file));
  } catch (const std::exception&) {
    sum.reset();
  }
  r.end_reason = !sum                                       ? "error"
                 : sum->end_reason == app::EndReason::kNone ? "none"
                                                            : app::to_string(sum->end_reason);
  if (r.exit_status == common::kExitFault && r.end_reason == "none") r.end_reason = "fault";
  r.success = r.exit_status == common::kExitOk && r.end_reason == "none";
  if (!sum) {
    r.sim_time_s = r.time_to_end_s = r.lateral_rms_m = r.apex_mean_m = r.apex_std_m =
        r.apex_error_m = r.restitution_estimate = std::nan("");
    r.hits = 0;
    return r;
  }
  r.sim_time_s = sum->sim_time_s;
  r.time_to_end_s = sum->end_reason != app::EndReason::kNone ? sum->time_to_end_s : sum->sim_time_s;
  r.hits = sum->hits;
  const bool apex = sum->apex_samples > 0;
  const bool lateral = sum->lateral_samples > 0;
  r.lateral_rms_m = lateral ? sum->lateral_rms_m : std::nan("");
  r.apex_mean_m = apex ? sum->apex_height_mean_m : std::nan("");
  r.apex_std_m = apex ? sum->apex_height_std_m : std::nan("");
  r.apex_error_m = apex ? std::abs(r.apex_mean_m - target_apex_m) : std::nan("");
  const auto extra = [&](const char* key) {
    const auto it = sum->extra.find(key);
    return it == sum->extra.end() ? std::nan("") : it->second;
  };
  r.restitution_estimate =
      extra("estimator_restitution_online") > 0.0 ? extra("estimator_restitution") : std::nan("");
  return r;
}

std::string episodes_csv(const std::vector<EpisodeResult>& rows) {
  std::string out = "episode,seed";
  for (const auto& [column, key] : parameter_columns()) out += "," + column;
  out += std::string(",") + kResultColumns + ",command\n";
  for (const EpisodeResult& r : rows) {
    out += std::to_string(r.episode.index) + "," + std::to_string(r.episode.seed);
    for (const auto& [column, key] : parameter_columns()) {
      std::string value;
      for (const auto& [k, v] : r.episode.sets) {
        if (k == key) value = v;
      }
      out += ',';
      out +=
          common::csv_field(value);  // (not "," + ...: GCC 12's -Wrestrict misfires on that at -O3)
    }
    out += "," + std::to_string(r.exit_status) + "," + (r.success ? "1" : "0") + "," +
           r.end_reason + "," + fmt(r.sim_time_s) + "," + fmt(r.time_to_end_s) + "," +
           std::to_string(r.hits) + "," + fmt(r.lateral_rms_m) + "," + fmt(r.apex_mean_m) + "," +
           fmt(r.apex_error_m) + "," + fmt(r.restitution_estimate) + "," +
           common::csv_field(r.command) + "\n";
  }
  return out;
}

std::vector<EpisodeResult> parse_episodes_csv(const std::string& text, const std::string& file) {
  std::vector<EpisodeResult> rows;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  const std::size_t params = parameter_columns().size();
  const std::size_t expected = 2 + params + 10 + 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1) continue;  // the header
    if (line.empty()) continue;
    const std::vector<std::string> f = common::split_csv_line(line);
    if (f.size() != expected) {
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(expected) + " fields, got " +
                               std::to_string(f.size()));
    }
    try {
      EpisodeResult r;
      r.episode.index = std::stoull(f[0]);
      r.episode.seed = std::stoull(f[1]);
      for (std::size_t i = 0; i < params; ++i) {
        if (!f[2 + i].empty()) r.episode.sets.emplace_back(parameter_columns()[i].second, f[2 + i]);
      }
      std::size_t c = 2 + params;
      r.exit_status = std::stoi(f[c++]);
      r.success = f[c++] == "1";
      r.end_reason = f[c++];
      r.sim_time_s = std::stod(f[c++]);
      r.time_to_end_s = std::stod(f[c++]);
      r.hits = std::stoull(f[c++]);
      r.lateral_rms_m = std::stod(f[c++]);
      r.apex_mean_m = std::stod(f[c++]);
      r.apex_error_m = std::stod(f[c++]);
      r.restitution_estimate = std::stod(f[c++]);
      r.command = f[c++];
      rows.push_back(std::move(r));
    } catch (const std::logic_error&) {
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": a field is not a number");
    }
  }
  return rows;
}

}  // namespace juggler::episodes
