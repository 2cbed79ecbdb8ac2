#include "juggler/replay/replay.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "juggler/common/csv.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/core/estimator.hpp"
#include "juggler/core/kinematics.hpp"
#include "juggler/core/supervisor.hpp"

namespace juggler::replay {

// The page's HTML, CSS and JavaScript: app/replay_page.html, embedded at build time.
extern const char* const kReplayPageTemplate;

namespace {

constexpr double kFrameRate_hz = 60.0;  // frames of motion per simulated second in the page
constexpr const char* kThreeJsDefault = "/usr/share/javascript/three/three.min.js";
constexpr std::string_view kThreeSlot = "/*__THREE_JS__*/";
constexpr std::string_view kDataSlot = "/*__REPLAY_DATA__*/";

// ---- JSON out -----------------------------------------------------------------------------

void num(std::string& out, double v, int digits = 17) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[40];
  const int n = std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  out.append(buf, static_cast<std::size_t>(n));
}

void str(std::string& out, const std::string& s) {
  out += '"';
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '<') {
      out += "\\u003c";  // never a `</script>` inside the page
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
}

template <typename V>
void vec(std::string& out, const V& v, int n) {
  out += '[';
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ',';
    num(out, v[i]);
  }
  out += ']';
}

std::string scene_json(const ReplayScene& s) {
  std::string o = "{\"format\":\"juggler-run 1\",\"config_file\":";
  str(o, s.config_file);
  o += ",\"robot_model_file\":";
  str(o, s.robot_model_file);
  o += ",\n\"robot\":{\"name\":";
  str(o, s.robot.name);
  o += ",\"joints\":[";
  for (int i = 0; i < core::kJoints; ++i) {
    const core::Joint& j = s.robot.joints[static_cast<std::size_t>(i)];
    o += i > 0 ? ",\n" : "\n";
    o += "{\"origin_xyz_m\":";
    vec(o, j.origin_xyz_m, 3);
    o += ",\"origin_rpy_rad\":";
    vec(o, j.origin_rpy_rad, 3);
    o += ",\"axis\":";
    vec(o, j.axis, 3);
    o += '}';
  }
  o += "],\n\"flange_offset_m\":";
  num(o, s.robot.flange_offset_m);
  const core::Paddle& p = s.robot.paddle;
  o += ",\"paddle\":{\"radius_m\":";
  num(o, p.radius_m);
  o += ",\"thickness_m\":";
  num(o, p.thickness_m);
  o += ",\"origin_xyz_m\":";
  vec(o, p.L7_T_paddle.translation(), 3);
  o += ",\"rotation_rows\":[";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (r + c > 0) o += ',';
      num(o, p.L7_T_paddle.linear()(r, c));
    }
  }
  o += "]},\"home_q_rad\":";
  vec(o, s.robot.q_home_rad, core::kJoints);
  o += "},\n\"law_center_m\":";
  vec(o, s.center_m, 2);
  o += ",\"paddle_home_z_m\":";
  num(o, s.paddle_home_z_m);
  o += ",\"apex_target_z_m\":";
  num(o, s.apex_target_z_m);
  o += ",\"ball_radius_m\":";
  num(o, s.ball_radius_m);
  o += ",\"control_period_s\":";
  num(o, s.control_period_s);
  o += "}";
  return o;
}

// ---- files --------------------------------------------------------------------------------

std::string read_all(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReplayError(path + ": cannot read " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_all(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw ReplayError("cannot write " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw ReplayError("cannot write " + path + ": " + ec.message());
}

// ---- telemetry in -------------------------------------------------------------------------

/// Columns of DIR/telemetry.csv by name; any may be missing (a hardware-in-the-loop run has no
/// ground truth, an older file no observations).
class CsvColumns {
 public:
  explicit CsvColumns(const std::string& header) {
    int i = 0;
    for (const std::string& name : common::split_csv_line(header)) index_[name] = i++;
  }
  [[nodiscard]] int find(const std::string& name) const {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<std::string, int> index_;
};

/// The columns that hold a core enum by name (`mode`, `health`: core::to_string) as the enum's
/// value in `row`; a file written before they were names holds the values, already read.
/// An unknown name stays NaN.
template <class Enum>
void decode_name(const std::vector<std::string>& fields, int column, std::size_t kinds,
                 std::vector<double>& row) {
  if (column < 0 || static_cast<std::size_t>(column) >= row.size()) return;
  double& v = row[static_cast<std::size_t>(column)];
  if (std::isfinite(v)) return;
  const std::string& text = fields[static_cast<std::size_t>(column)];
  for (std::size_t k = 0; k < kinds; ++k) {
    if (text == core::to_string(static_cast<Enum>(k))) {
      v = static_cast<double>(k);
      return;
    }
  }
}

struct Channel3 {
  int x = -1, y = -1, z = -1;
  [[nodiscard]] bool present() const noexcept { return x >= 0 && y >= 0 && z >= 0; }
};

Channel3 channel3(const CsvColumns& cols, const std::string& prefix) {
  return {cols.find(prefix + "_x"), cols.find(prefix + "_y"), cols.find(prefix + "_z")};
}

double at(const std::vector<double>& row, int i) {
  return i >= 0 && static_cast<std::size_t>(i) < row.size() ? row[static_cast<std::size_t>(i)]
                                                            : std::nan("");
}

bool finite3(const std::vector<double>& row, const Channel3& c) {
  return std::isfinite(at(row, c.x)) && std::isfinite(at(row, c.y)) && std::isfinite(at(row, c.z));
}

/// The decimated telemetry as JSON arrays, built while the CSV streams past.
struct Frames {
  std::string t, q, ball, est, mode, hits, faults;
  std::string obs_t, obs_p;
  std::string ev_mode, ev_fault, ev_impact;
  std::uint64_t n = 0, obs = 0, impacts = 0;
  bool any_truth = false;

  static void sep(std::string& s) {
    if (!s.empty()) s += ',';
  }
  void add3(std::string& s, const std::vector<double>& row, const Channel3& c, int digits) {
    sep(s);
    num(s, at(row, c.x), digits);
    s += ',';
    num(s, at(row, c.y), digits);
    s += ',';
    num(s, at(row, c.z), digits);
  }
};

std::string names_json(bool modes) {
  std::string o = "[";
  const std::size_t n = modes ? core::kModeKinds : core::kFaultKinds;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) o += ',';
    str(o, modes ? core::to_string(static_cast<core::Mode>(i))
                 : core::to_string(static_cast<core::Fault>(i)));
  }
  return o + "]";
}

}  // namespace

ReplayScene replay_scene(const cfg::Config& config, double period_s) {
  ReplayScene s;
  s.config_file = config.file;
  s.robot_model_file = config.robot_model_file;
  s.robot = config.robot;
  s.center_m = config.law.center;
  core::PaddleKinematics home;
  core::Kinematics(config.robot).paddle(config.robot.q_home_rad, home);
  s.paddle_home_z_m = home.W_T_paddle.translation().z();
  s.ball_radius_m = config.estimator.ball_radius_m;
  // The law's apex target is for the ball's centre, above the paddle's home height (law.cpp).
  s.apex_target_z_m = s.paddle_home_z_m + s.ball_radius_m + config.law.apex_height_m;
  s.control_period_s = period_s;
  return s;
}

std::string three_js_path() {
  const char* env = std::getenv("JUGGLER_THREE_JS");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(kThreeJsDefault);
}

ReplayScene read_run_json(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / "run.json").string();
  if (!std::filesystem::exists(path)) {
    throw ReplayError(path + ": not found (written by `juggler --log DIR`; or pass --config)");
  }
  try {
    const YAML::Node n = YAML::LoadFile(path);  // JSON is YAML
    if (n["format"].as<std::string>() != "juggler-run 1") {
      throw ReplayError(path + ": format is not \"juggler-run 1\"");
    }
    ReplayScene s;
    s.config_file = n["config_file"].as<std::string>();
    s.robot_model_file = n["robot_model_file"].as<std::string>();
    const YAML::Node r = n["robot"];
    s.robot.name = r["name"].as<std::string>();
    if (!r["joints"].IsSequence() ||
        r["joints"].size() != static_cast<std::size_t>(core::kJoints)) {
      throw ReplayError(path + ": robot.joints: expected 7 joints");
    }
    auto v3 = [](const YAML::Node& a) {
      return core::Vec3(a[0].as<double>(), a[1].as<double>(), a[2].as<double>());
    };
    for (std::size_t i = 0; i < static_cast<std::size_t>(core::kJoints); ++i) {
      const YAML::Node j = r["joints"][i];
      s.robot.joints[i].origin_xyz_m = v3(j["origin_xyz_m"]);
      s.robot.joints[i].origin_rpy_rad = v3(j["origin_rpy_rad"]);
      s.robot.joints[i].axis = v3(j["axis"]);
    }
    s.robot.flange_offset_m = r["flange_offset_m"].as<double>();
    const YAML::Node p = r["paddle"];
    s.robot.paddle.radius_m = p["radius_m"].as<double>();
    s.robot.paddle.thickness_m = p["thickness_m"].as<double>();
    s.robot.paddle.L7_T_paddle.translation() = v3(p["origin_xyz_m"]);
    for (std::size_t k = 0; k < 9; ++k) {
      s.robot.paddle.L7_T_paddle.linear()(static_cast<int>(k / 3), static_cast<int>(k % 3)) =
          p["rotation_rows"][k].as<double>();
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(core::kJoints); ++i) {
      s.robot.q_home_rad[static_cast<int>(i)] = r["home_q_rad"][i].as<double>();
    }
    s.center_m = {n["law_center_m"][0].as<double>(), n["law_center_m"][1].as<double>()};
    s.paddle_home_z_m = n["paddle_home_z_m"].as<double>();
    s.apex_target_z_m = n["apex_target_z_m"].as<double>();
    s.ball_radius_m = n["ball_radius_m"].as<double>();
    s.control_period_s = n["control_period_s"].as<double>();
    return s;
  } catch (const YAML::Exception& e) {
    throw ReplayError(path + ": " + e.what());
  }
}

ReplayStats write_replay(const std::string& dir, const ReplayScene& scene) {
  write_all((std::filesystem::path(dir) / "run.json").string(), scene_json(scene) + "\n");
  return write_replay_page(dir, scene);
}

namespace {

// three.js as the page inlines it. Throws ReplayError.
std::string three_js_source() {
  const std::string three_path = three_js_path();
  if (!std::filesystem::exists(three_path)) {
    throw ReplayError(three_path + ": not found; the replay page inlines three.js from it " +
                      "(install Debian's libjs-three, or set JUGGLER_THREE_JS)");
  }
  std::string three = read_all(three_path, "three.js");
  if (three.find("</script") != std::string::npos) {
    throw ReplayError(three_path + ": contains `</script`, cannot be inlined");
  }
  return three;
}

// `[t,value]` appended to an event list.
void event(std::string& list, double t, double value) {
  Frames::sep(list);
  list += '[';
  num(list, t, 10);
  list += ',';
  num(list, value);
  list += ']';
}

// The telemetry's rows as the page's frames: one on a 60 Hz grid (the first row at or after
// each grid time), plus every row with an event (an impact, a mode or fault change), plus the
// run's last cycle; every new observation; the events themselves.
class FrameReader {
 public:
  FrameReader(const std::string& csv_path, const std::string& header)
      : csv_path_(csv_path), cols_(header) {
    c_t_ = cols_.find("t_s");
    for (int i = 0; i < core::kJoints; ++i) {
      std::string name = "q";
      name += static_cast<char>('1' + i);
      c_q_[i] = cols_.find(name);
    }
    if (c_t_ < 0) throw ReplayError(csv_path + ": no t_s column");
    for (const int c : c_q_) {
      if (c < 0) throw ReplayError(csv_path + ": needs the joint columns q1..q7");
    }
    c_mode_ = cols_.find("mode");
    c_health_ = cols_.find("health");
    // The counter that marks impacts: the plant's in simulation, the estimator's otherwise.
    const int c_hits = cols_.find("hits");
    truth_hits_ = c_hits >= 0;
    c_counter_ = truth_hits_ ? c_hits : cols_.find("est_impacts");
    c_faults_ = cols_.find("faults");
    c_ball_ = channel3(cols_, "ball");
    c_est_ = channel3(cols_, "est");
    c_obs_ = channel3(cols_, "obs");
  }

  /// One line of the CSV after the header.
  void add(const std::string& line) {
    common::split_csv_line(line, fields_);
    row_.clear();
    for (const std::string& text : fields_) row_.push_back(common::csv_number(text));
    decode_name<core::Mode>(fields_, c_mode_, core::kModeKinds, row_);
    decode_name<core::EstimatorHealth>(fields_, c_health_, core::kEstimatorHealthKinds, row_);
    const double t = at(row_, c_t_);
    if (!std::isfinite(t)) return;
    ++rows_;
    bool keep = t >= next_t_;
    if (have_prev_) {
      keep = events(t) || keep;
    } else if (std::isfinite(at(row_, c_mode_))) {
      event(f_.ev_mode, t, at(row_, c_mode_));
    }
    observation(t);
    if (keep) {
      emit(row_);
      // The extra frames for events do not shift the grid; a gap in the telemetry restarts it.
      if (t >= next_t_) {
        next_t_ = have_prev_ ? next_t_ + kFrameDt_s : t + kFrameDt_s;
        if (next_t_ <= t) next_t_ = t + kFrameDt_s;
      }
    }
    prev_kept_ = keep;
    prev_.swap(row_);
    have_prev_ = true;
  }

  /// The frames, the run's last cycle among them. Throws ReplayError for a file without rows.
  const Frames& finish() {
    if (rows_ == 0) throw ReplayError(csv_path_ + ": no rows");
    if (!prev_kept_) emit(prev_);
    return f_;
  }
  [[nodiscard]] std::uint64_t rows() const { return rows_; }
  [[nodiscard]] bool truth_hits() const { return truth_hits_; }

 private:
  static constexpr double kFrameDt_s = 1.0 / kFrameRate_hz;

  // The events between the previous row and this one; true when there was one.
  bool events(double t) {
    bool any = false;
    const double counter = at(row_, c_counter_), counter_prev = at(prev_, c_counter_);
    if (std::isfinite(counter) && std::isfinite(counter_prev) && counter > counter_prev) {
      any = true;  // an impact: its cycle is always a frame
      for (double k = counter_prev; k < counter; k += 1.0) {
        Frames::sep(f_.ev_impact);
        num(f_.ev_impact, t, 10);
        ++f_.impacts;
      }
    }
    const double m = at(row_, c_mode_), m_prev = at(prev_, c_mode_);
    if (std::isfinite(m) && m != m_prev) {
      any = true;
      event(f_.ev_mode, t, m);
    }
    const double fl = at(row_, c_faults_), fl_prev = at(prev_, c_faults_);
    if (std::isfinite(fl) && fl != fl_prev) {
      any = true;
      event(f_.ev_fault, t, fl);
    }
    return any;
  }

  void observation(double t) {
    if (!finite3(row_, c_obs_)) return;
    const double o[3] = {at(row_, c_obs_.x), at(row_, c_obs_.y), at(row_, c_obs_.z)};
    if (o[0] == last_obs_[0] && o[1] == last_obs_[1] && o[2] == last_obs_[2]) return;
    Frames::sep(f_.obs_t);
    num(f_.obs_t, t, 10);
    f_.add3(f_.obs_p, row_, c_obs_, 7);
    ++f_.obs;
    for (int k = 0; k < 3; ++k) last_obs_[k] = o[k];
  }

  void emit(const std::vector<double>& r) {
    Frames::sep(f_.t);
    num(f_.t, at(r, c_t_), 10);
    for (int i = 0; i < core::kJoints; ++i) {
      Frames::sep(f_.q);
      num(f_.q, at(r, c_q_[i]), 8);
    }
    f_.add3(f_.ball, r, c_ball_, 7);
    // No track: the estimate is nan (older files: zeros), shown as none.
    if (at(r, c_health_) == static_cast<double>(core::EstimatorHealth::kNoTrack)) {
      Frames::sep(f_.est);
      f_.est += "null,null,null";
    } else {
      f_.add3(f_.est, r, c_est_, 7);
    }
    Frames::sep(f_.mode);
    num(f_.mode, at(r, c_mode_));
    Frames::sep(f_.hits);
    num(f_.hits, at(r, c_counter_));
    Frames::sep(f_.faults);
    num(f_.faults, at(r, c_faults_));
    if (finite3(r, c_ball_)) f_.any_truth = true;
    ++f_.n;
  }

  const std::string csv_path_;
  const CsvColumns cols_;
  int c_t_ = -1, c_q_[core::kJoints] = {}, c_mode_ = -1, c_health_ = -1, c_counter_ = -1,
      c_faults_ = -1;
  bool truth_hits_ = false;
  Channel3 c_ball_{}, c_est_{}, c_obs_{};
  Frames f_;
  std::vector<double> row_, prev_;
  std::vector<std::string> fields_;
  std::uint64_t rows_ = 0;
  double next_t_ = -1e300;
  double last_obs_[3] = {std::nan(""), std::nan(""), std::nan("")};
  bool have_prev_ = false, prev_kept_ = false;
};

// The page's data: the scene, the frames, the observations and the events, as JSON.
std::string page_data(const ReplayScene& scene, const std::string& csv_path, const Frames& f,
                      bool truth_hits) {
  std::string data = "{\"scene\":" + scene_json(scene);
  data += ",\n\"source\":";
  str(data, csv_path);
  data += ",\"mode_names\":" + names_json(true) + ",\"fault_names\":" + names_json(false);
  data += ",\"ground_truth\":";
  data += f.any_truth ? "true" : "false";
  data += ",\"impact_counter\":";
  str(data, truth_hits ? "hits" : "est_impacts");
  data += ",\n\"frames\":{\"t\":[" + f.t + "],\n\"q\":[" + f.q + "],\n\"ball\":";
  data += f.any_truth ? "[" + f.ball + "]" : std::string("null");
  data += ",\n\"est\":[" + f.est + "],\n\"mode\":[" + f.mode + "],\n\"hits\":[" + f.hits +
          "],\n\"faults\":[" + f.faults + "]},\n\"obs\":{\"t\":[" + f.obs_t + "],\n\"p\":[" +
          f.obs_p + "]},\n\"events\":{\"mode\":[" + f.ev_mode + "],\"fault\":[" + f.ev_fault +
          "],\n\"impact\":[" + f.ev_impact + "]}}";
  return data;
}

// The template with three.js and the data in their slots.
std::string fill_page(const std::string& three, const std::string& data) {
  std::string page(kReplayPageTemplate);
  const std::size_t three_at = page.find(kThreeSlot);
  if (three_at == std::string::npos)
    throw ReplayError("replay page template lacks its three.js slot");
  page.replace(three_at, kThreeSlot.size(), three);
  const std::size_t data_at = page.find(kDataSlot);
  if (data_at == std::string::npos) throw ReplayError("replay page template lacks its data slot");
  page.replace(data_at, kDataSlot.size(), data);
  return page;
}

}  // namespace

ReplayStats write_replay_page(const std::string& dir, const ReplayScene& scene) {
  const std::string csv_path = (std::filesystem::path(dir) / "telemetry.csv").string();
  const std::string three = three_js_source();
  std::ifstream csv(csv_path);
  if (!csv) throw ReplayError(csv_path + ": cannot read the telemetry");
  std::string line;
  if (!std::getline(csv, line)) throw ReplayError(csv_path + ": empty");
  FrameReader reader(csv_path, line);
  while (std::getline(csv, line)) {
    if (!line.empty()) reader.add(line);
  }
  const Frames& f = reader.finish();
  const std::string page = fill_page(three, page_data(scene, csv_path, f, reader.truth_hits()));

  ReplayStats stats;
  stats.page = (std::filesystem::path(dir) / "replay.html").string();
  write_all(stats.page, page);
  stats.rows = reader.rows();
  stats.frames = f.n;
  stats.impacts = f.impacts;
  stats.observations = f.obs;
  stats.bytes = page.size();
  stats.ground_truth = f.any_truth;
  return stats;
}

namespace {
void report(const ReplayStats& s) {
  std::fprintf(stderr,
               "juggler: wrote the replay %s (%.1f MB; %llu frames from %llu rows, %llu impacts, "
               "%llu observations, ball from %s)\n",
               s.page.c_str(), static_cast<double>(s.bytes) / 1e6,
               static_cast<unsigned long long>(s.frames), static_cast<unsigned long long>(s.rows),
               static_cast<unsigned long long>(s.impacts),
               static_cast<unsigned long long>(s.observations),
               s.ground_truth ? "ground truth" : "the estimate");
}
}  // namespace

bool write_replay(const std::string& dir, const cfg::Config& config, double period_s) noexcept {
  try {
    report(write_replay(dir, replay_scene(config, period_s)));
    return true;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler: replay page not written: %s\n", e.what());
    return false;
  }
}

int replay_command(const std::string& dir, const std::string& config_file,
                   const cfg::DeploymentRegistry& deployments) {
  ReplayScene scene;
  try {
    if (!config_file.empty()) {
      // The period is the arm's, not the config's: keep the one the run recorded, if any.
      double period_s = 0.0;
      try {
        period_s = read_run_json(dir).control_period_s;
      } catch (const std::exception&) {
      }
      scene = replay_scene(cfg::load_config(config_file, {}, deployments), period_s);
    }
  } catch (const cfg::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return common::kExitUsage;
  }
  try {
    report(config_file.empty() ? write_replay_page(dir, read_run_json(dir))
                               : write_replay(dir, scene));
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler: replay page not written: %s\n", e.what());
    return common::kExitFault;
  }
}

}  // namespace juggler::replay
