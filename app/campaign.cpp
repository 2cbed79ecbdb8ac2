#include "campaign.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <CLI/CLI.hpp>

#include <cerrno>
#include <csignal>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "cli.hpp"
#include "juggler/cfg/tree.hpp"
#include "juggler/common/csv.hpp"
#include "run.hpp"

namespace juggler::app {
namespace {

namespace fs = std::filesystem;
using cfg::Map;
using cfg::Presence;
using cfg::Tree;

std::string fmt(double v) {
  if (!std::isfinite(v)) return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A parameter: a number (fixed) or [lo, hi] (uniform), each inside `allowed`.
void read_range(Map& m, std::string_view key, DrawRange& out, const cfg::Range& allowed) {
  const Tree* value = m.take(key, Presence::kOptional);
  if (value == nullptr) return;
  const std::string path = m.path_of(key);
  if (value->kind == Tree::Kind::kList) {
    const std::vector<Tree>& items = cfg::expect_list(*value, path, 2, "numbers [lo, hi]");
    cfg::convert(items[0], path + "[0]", out.lo, allowed);
    cfg::convert(items[1], path + "[1]", out.hi, allowed);
    if (out.hi < out.lo) {
      cfg::fail(value->origin, path,
                "expected [lo, hi] with lo <= hi, got [" + cfg::number_text(out.lo) + ", " +
                    cfg::number_text(out.hi) + "]");
    }
  } else {
    cfg::convert(*value, path, out.lo, allowed);
    out.hi = out.lo;
  }
  out.set = true;
}

// splitmix64: decorrelates (seed, index) into the state of one episode's generator.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from the generator's bits (portable, unlike std::uniform_real_distribution).
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

double draw(const DrawRange& r, double u) { return r.lo + u * (r.hi - r.lo); }

std::string quote_shell(const std::string& s) {
  if (s.find_first_of(" []',\"$*?") == std::string::npos) return s;
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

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

// Nearest-rank percentile of sorted `v` (deterministic; p in [0, 1]).
double percentile_sorted(const std::vector<double>& v, double p) {
  if (v.empty()) return std::nan("");
  const double rank = std::ceil(p * static_cast<double>(v.size()));
  const auto k = static_cast<std::size_t>(std::max(1.0, rank)) - 1;
  return v[std::min(k, v.size() - 1)];
}

struct Meta {
  std::string name;
  std::uint64_t episodes = 0;
  double target_apex_m = 0.5;
};

std::string meta_text(const Meta& m) {
  return "name=" + m.name + "\nepisodes=" + std::to_string(m.episodes) +
         "\ntarget_apex_m=" + fmt(m.target_apex_m) + "\n";
}

Meta read_meta(const std::string& dir) {
  Meta m;
  std::istringstream in(read_text(dir + "/campaign.meta"));
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "name") m.name = v;
    if (k == "episodes") m.episodes = std::stoull(v);
    if (k == "target_apex_m") m.target_apex_m = std::stod(v);
  }
  return m;
}

// Writes the table and the summary of a complete campaign into `dir`.
void write_tables(const std::string& dir, const Meta& meta, std::vector<EpisodeResult> rows) {
  std::sort(rows.begin(), rows.end(), [](const EpisodeResult& a, const EpisodeResult& b) {
    return a.episode.index < b.episode.index;
  });
  write_text(dir + "/episodes.csv", episodes_csv(rows));
  write_text(dir + "/summary.md", campaign_summary_md(meta.name, meta.target_apex_m, rows));
}

bool parse_shard(const std::string& text, std::uint64_t& k, std::uint64_t& n) {
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) return false;
  try {
    k = std::stoull(text.substr(0, slash));
    n = std::stoull(text.substr(slash + 1));
  } catch (const std::exception&) {
    return false;
  }
  return n >= 1 && k >= 1 && k <= n;
}

int merge_main(int argc, char** argv) {
  CLI::App cli{"juggler campaign merge: merge shard directories into one campaign table"};
  std::string out_dir;
  std::vector<std::string> shards;
  cli.add_option("--out", out_dir, "directory for the merged episodes.csv and summary.md")
      ->required();
  cli.add_option("shards", shards, "shard directories (juggler campaign --shard K/N --out ...)")
      ->required();
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler campaign merge"))
    return *status;
  try {
    std::vector<EpisodeResult> rows;
    Meta meta;
    for (std::size_t i = 0; i < shards.size(); ++i) {
      const Meta m = read_meta(shards[i]);
      if (i == 0) meta = m;
      if (m.name != meta.name || m.episodes != meta.episodes ||
          fmt(m.target_apex_m) != fmt(meta.target_apex_m)) {
        throw std::runtime_error("campaign merge: " + shards[i] + " is from another campaign (" +
                                 m.name + ", " + std::to_string(m.episodes) + " episodes)");
      }
      const std::string file = shards[i] + "/episodes.csv";
      for (EpisodeResult& r : parse_episodes_csv(read_text(file), file))
        rows.push_back(std::move(r));
    }
    std::vector<int> seen(meta.episodes, 0);
    for (const EpisodeResult& r : rows) {
      if (r.episode.index >= meta.episodes || seen[r.episode.index]++ > 0) {
        throw std::runtime_error("campaign merge: episode " + std::to_string(r.episode.index) +
                                 " is out of range or in two shards");
      }
    }
    for (std::uint64_t i = 0; i < meta.episodes; ++i) {
      if (seen[i] == 0) {
        throw std::runtime_error("campaign merge: episode " + std::to_string(i) +
                                 " is missing (a shard did not finish?)");
      }
    }
    fs::create_directories(out_dir);
    write_text(out_dir + "/campaign.meta", meta_text(meta));
    write_tables(out_dir, meta, rows);
    std::printf("merged %zu episodes of %s from %zu shards into %s/episodes.csv and summary.md\n",
                rows.size(), meta.name.c_str(), shards.size(), out_dir.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler %s\n", e.what());
    return common::kExitFault;
  }
}

// A `set:` entry and the draws must not both write a key: the drawn values are the campaign's
// point (its table shows them), and before this refusal the check before the run let the draw
// win while the episode's command line let `set:` win. The drawn keys are those draw_episode
// writes, the same for every episode of the campaign.
void refuse_sets_of_drawn_keys(const CampaignSpec& spec, const std::vector<cfg::Origin>& origins) {
  const Episode drawn = draw_episode(spec, 0, 0.0, 0.0);
  for (std::size_t i = 0; i < spec.sets.size(); ++i) {
    const std::string& kv = spec.sets[i];
    const std::string key = kv.substr(0, kv.find('='));
    const std::string path = "set[" + std::to_string(i) + "]";
    if (key == "seed") {
      cfg::fail(origins[i], path,
                "expected a key the episodes do not draw, got " + kv +
                    " (each episode's seed is drawn from the campaign's `seed`)");
    }
    for (const auto& [drawn_key, value] : drawn.sets) {
      const bool same = key == drawn_key;
      const bool holds = drawn_key.rfind(key + ".", 0) == 0;  // `set: sim.ball={...}`
      const bool inside = key.rfind(drawn_key + ".", 0) == 0;
      if (same || holds || inside) {
        cfg::fail(origins[i], path,
                  "expected a key the episodes do not draw, got " + kv + " (draw: sets " +
                      drawn_key + " per episode; drop one of the two)");
      }
    }
  }
}

}  // namespace

CampaignSpec load_campaign(const std::string& file) {
  CampaignSpec spec;
  spec.file = file;
  const Tree root = cfg::read_yaml(file, cfg::Origin{file, 0}, "campaign");
  Map m(root, "");
  m.required("name", spec.name);
  std::string config;
  m.required("config", config);
  const fs::path config_path = fs::path(file).parent_path() / config;
  spec.config_file = fs::weakly_canonical(config_path).string();
  m.required("episodes", spec.episodes, cfg::closed(1, 1e7));
  m.required("seed", spec.seed, cfg::kNonNegative);
  m.optional("duration_s", spec.duration_s, cfg::up_to(1e6));
  if (const Tree* sets = m.take("set", Presence::kOptional)) {
    if (sets->kind != Tree::Kind::kList) {
      cfg::fail(sets->origin, m.path_of("set"), "expected a list of KEY=VALUE strings");
    }
    for (std::size_t i = 0; i < sets->items.size(); ++i) {
      std::string kv;
      cfg::convert(sets->items[i], m.path_of("set") + "[" + std::to_string(i) + "]", kv);
      if (kv.find('=') == std::string::npos || kv.front() == '=') {
        cfg::fail(sets->items[i].origin, m.path_of("set") + "[" + std::to_string(i) + "]",
                  "expected KEY=VALUE, got " + kv);
      }
      spec.sets.push_back(kv);
      spec.set_origins.push_back(sets->items[i].origin);
    }
  }
  m.section("draw", [&](Map& d) {
    if (const Tree* c = d.take("start_center_m", Presence::kOptional)) {
      Eigen::Vector2d xy;
      cfg::convert(*c, d.path_of("start_center_m"), xy, cfg::closed(-5.0, 5.0));
      spec.has_start_center = true;
      spec.start_center_x_m = xy.x();
      spec.start_center_y_m = xy.y();
    }
    read_range(d, "start_radius_m", spec.start_radius_m, cfg::closed(0.0, 2.0));
    read_range(d, "start_height_m", spec.start_height_m, cfg::closed(0.0, 5.0));
    read_range(d, "start_speed_xy_mps", spec.start_speed_xy_mps, cfg::closed(0.0, 10.0));
    read_range(d, "start_velocity_z_mps", spec.start_velocity_z_mps, cfg::closed(-10.0, 10.0));
    if (const Tree* balls = d.take("balls", Presence::kOptional)) {
      if (balls->kind != Tree::Kind::kList || balls->items.empty()) {
        cfg::fail(balls->origin, d.path_of("balls"),
                  "expected a list of {name, mass_kg, radius_m}, got " + cfg::describe(*balls));
      }
      for (std::size_t i = 0; i < balls->items.size(); ++i) {
        const Tree& item = balls->items[i];
        const std::string path = d.path_of("balls") + "[" + std::to_string(i) + "]";
        if (item.kind != Tree::Kind::kMap) {
          cfg::fail(item.origin, path,
                    "expected a map {name, mass_kg, radius_m}, got " + cfg::describe(item));
        }
        Map b(item, path);
        BallKind kind;
        b.required("name", kind.name);
        b.required("mass_kg", kind.mass_kg, cfg::closed(0.0005, 1.0));
        b.required("radius_m", kind.radius_m, cfg::closed(0.005, 0.2));
        b.done();
        spec.balls.push_back(kind);
      }
    }
    read_range(d, "restitution", spec.restitution, cfg::kFraction);
    read_range(d, "drag_coefficient", spec.drag_coefficient, cfg::closed(0.0, 2.0));
    read_range(d, "camera_rate_hz", spec.camera_rate_hz, cfg::closed(1.0, 2000.0));
    read_range(d, "camera_latency_s", spec.camera_latency_s, cfg::closed(0.0, 0.5));
    read_range(d, "camera_noise_m", spec.camera_noise_m, cfg::closed(0.0, 0.1));
    read_range(d, "camera_dropout_probability", spec.camera_dropout_probability, cfg::kProbability);
    if (const Tree* robots = d.take("robots", Presence::kOptional)) {
      if (robots->kind != Tree::Kind::kList || robots->items.empty()) {
        cfg::fail(robots->origin, d.path_of("robots"),
                  "expected a list of robot models, got " + cfg::describe(*robots));
      }
      for (std::size_t i = 0; i < robots->items.size(); ++i) {
        std::string model;
        cfg::convert(robots->items[i], d.path_of("robots") + "[" + std::to_string(i) + "]", model);
        spec.robots.push_back(model);
      }
    }
  });
  m.done();
  refuse_sets_of_drawn_keys(spec, spec.set_origins);
  return spec;
}

Episode draw_episode(const CampaignSpec& spec, std::uint64_t index, double axis_x, double axis_y) {
  std::mt19937_64 g(mix(mix(spec.seed) ^ index));
  std::array<double, 16> u{};
  for (double& x : u) x = unit(g);  // a fixed sequence: each parameter has its own draw
  Episode e;
  e.index = index;
  e.seed = g() % 1000000007ULL;
  auto set = [&](const std::string& key, const std::string& value) {
    e.sets.emplace_back(key, value);
  };
  if (!spec.robots.empty()) {
    const auto k =
        std::min(spec.robots.size() - 1,
                 static_cast<std::size_t>(u[0] * static_cast<double>(spec.robots.size())));
    set("robot.model", spec.robots[k]);
  }
  if (spec.start_radius_m.set || spec.start_height_m.set) {
    // Uniform over the annulus's area.
    const double r0 = spec.start_radius_m.lo, r1 = spec.start_radius_m.hi;
    const double r = std::sqrt(r0 * r0 + u[1] * (r1 * r1 - r0 * r0));
    const double phi = 2.0 * 3.14159265358979323846 * u[2];
    const double z = spec.start_height_m.set ? draw(spec.start_height_m, u[3]) : 1.0;
    set("sim.ball.start_position", "[" + fmt(axis_x + r * std::cos(phi)) + "," +
                                       fmt(axis_y + r * std::sin(phi)) + "," + fmt(z) + "]");
  }
  if (spec.start_speed_xy_mps.set || spec.start_velocity_z_mps.set) {
    const double v = spec.start_speed_xy_mps.set ? draw(spec.start_speed_xy_mps, u[4]) : 0.0;
    const double psi = 2.0 * 3.14159265358979323846 * u[5];
    const double vz = spec.start_velocity_z_mps.set ? draw(spec.start_velocity_z_mps, u[6]) : 0.0;
    set("sim.ball.start_velocity",
        "[" + fmt(v * std::cos(psi)) + "," + fmt(v * std::sin(psi)) + "," + fmt(vz) + "]");
  }
  if (!spec.balls.empty()) {
    const auto k =
        std::min(spec.balls.size() - 1,
                 static_cast<std::size_t>(u[7] * static_cast<double>(spec.balls.size())));
    set("sim.ball.mass_kg", fmt(spec.balls[k].mass_kg));
    set("sim.ball.radius_m", fmt(spec.balls[k].radius_m));
  }
  if (spec.restitution.set) set("sim.ball.restitution", fmt(draw(spec.restitution, u[8])));
  if (spec.drag_coefficient.set) {
    set("sim.ball.drag_coefficient", fmt(draw(spec.drag_coefficient, u[9])));
  }
  if (spec.camera_rate_hz.set) set("sim.camera.rate_hz", fmt(draw(spec.camera_rate_hz, u[10])));
  if (spec.camera_latency_s.set) {
    set("sim.camera.latency_s", fmt(draw(spec.camera_latency_s, u[11])));
  }
  if (spec.camera_noise_m.set) set("sim.camera.noise_m", fmt(draw(spec.camera_noise_m, u[12])));
  if (spec.camera_dropout_probability.set) {
    set("sim.camera.dropout_probability", fmt(draw(spec.camera_dropout_probability, u[13])));
  }
  return e;
}

void wilson_interval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi) {
  if (n == 0) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double z2 = z * z;
  const double centre = (p + z2 / (2.0 * nn)) / (1.0 + z2 / nn);
  const double half = z / (1.0 + z2 / nn) * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  lo = std::max(0.0, centre - half);
  hi = std::min(1.0, centre + half);
}

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("campaign: cannot find the juggler binary (/proc/self/exe)");
  return p.string();
}

std::string read_text(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("campaign: cannot read " + file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const std::string& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw std::runtime_error("campaign: cannot write " + file);
}

std::string shell_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) line += (line.empty() ? "" : " ") + quote_shell(a);
  return line;
}

std::vector<std::string> episode_overrides(const Episode& e,
                                           const std::vector<std::string>& extra_sets) {
  std::vector<std::string> sets;
  for (const auto& [k, v] : e.sets) sets.push_back(k + "=" + v);
  sets.insert(sets.end(), extra_sets.begin(), extra_sets.end());
  return sets;
}

std::vector<std::string> episode_argv(const std::string& exe, const std::string& config_file,
                                      double duration_s, const Episode& e,
                                      const std::vector<std::string>& extra_sets,
                                      const std::string& data_dir) {
  std::vector<std::string> a{exe,
                             "--config",
                             config_file,
                             "--duration",
                             fmt(duration_s),
                             "--seed",
                             std::to_string(e.seed)};
  for (const std::string& set : episode_overrides(e, extra_sets)) {
    a.push_back("--set");
    a.push_back(set);
  }
  if (!data_dir.empty()) {
    a.push_back("--data-dir");
    a.push_back(data_dir);
  }
  return a;
}

namespace {

volatile std::sig_atomic_t g_signals = 0;
std::string g_program = "juggler";
struct sigaction g_old_int {
}, g_old_term{};

void on_interrupt(int) { g_signals = g_signals + 1; }
void on_child(int) {}

// SIGCHLD, SIGINT and SIGTERM blocked while run_jobs decides, with a SIGCHLD handler so that
// sigsuspend wakes when a child ends; restored on every path out.
class PoolSignals {
 public:
  PoolSignals() {
    struct sigaction chld {};
    chld.sa_handler = on_child;
    sigemptyset(&chld.sa_mask);
    chld.sa_flags = SA_NOCLDSTOP;
    (void)sigaction(SIGCHLD, &chld, &old_chld_);
    sigset_t block;
    sigemptyset(&block);
    for (int s : {SIGCHLD, SIGINT, SIGTERM}) sigaddset(&block, s);
    (void)sigprocmask(SIG_BLOCK, &block, &old_mask_);
    wait_mask_ = old_mask_;
    for (int s : {SIGCHLD, SIGINT, SIGTERM}) sigdelset(&wait_mask_, s);
  }
  ~PoolSignals() {
    (void)sigprocmask(SIG_SETMASK, &old_mask_, nullptr);
    (void)sigaction(SIGCHLD, &old_chld_, nullptr);
  }
  PoolSignals(const PoolSignals&) = delete;
  PoolSignals& operator=(const PoolSignals&) = delete;
  // Until a child ends or a signal comes (atomically unblocked: nothing is missed in between).
  void wait() const { (void)sigsuspend(&wait_mask_); }
  const sigset_t& old_mask() const { return old_mask_; }

 private:
  struct sigaction old_chld_ {};
  sigset_t old_mask_{}, wait_mask_{};
};

[[noreturn]] void exec_job(const EpisodeJob& job, const sigset_t& mask) {
  (void)setpgid(0, 0);  // out of the terminal's process group: Ctrl-C is the pool's to handle
  (void)sigprocmask(SIG_SETMASK, &mask, nullptr);
  const int fd = ::open(job.log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    (void)dup2(fd, STDOUT_FILENO);
    (void)dup2(fd, STDERR_FILENO);
    (void)close(fd);
  }
  std::vector<char*> cargv;
  for (const std::string& s : job.argv) cargv.push_back(const_cast<char*>(s.c_str()));
  cargv.push_back(nullptr);
  execv(cargv[0], cargv.data());
  _exit(common::kExitExecFailed);
}

}  // namespace

InterruptGuard::InterruptGuard(std::string program) {
  g_program = std::move(program);
  g_signals = 0;
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a wait returns to look at the count
  (void)sigaction(SIGINT, &sa, &g_old_int);
  (void)sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  (void)sigaction(SIGINT, &g_old_int, nullptr);
  (void)sigaction(SIGTERM, &g_old_term, nullptr);
}

int InterruptGuard::count() { return static_cast<int>(g_signals); }

EpisodeJournal::EpisodeJournal(const std::string& file, bool resume) {
  std::string kept;
  if (resume && fs::exists(file)) {
    std::istringstream in(read_text(file));
    std::string line;
    while (std::getline(in, line)) {
      if (in.eof()) break;  // no newline after it: torn by a kill, its episode runs again
      const std::size_t space = line.find(' ');
      if (space == std::string::npos) continue;
      try {
        done_[line.substr(space + 1)] = std::stoi(line.substr(0, space));
        kept += line + "\n";
      } catch (const std::logic_error&) {
        continue;
      }
    }
  }
  out_ = std::fopen(file.c_str(), "w");
  if (out_ == nullptr) throw std::runtime_error("cannot write " + file);
  if (std::fputs(kept.c_str(), out_) < 0 || std::fflush(out_) != 0) {
    throw std::runtime_error("cannot write " + file);
  }
}

EpisodeJournal::~EpisodeJournal() {
  if (out_ != nullptr) (void)std::fclose(out_);
}

std::optional<int> EpisodeJournal::status_of(const std::string& key) const {
  const auto it = done_.find(key);
  if (it == done_.end()) return std::nullopt;
  return it->second;
}

void EpisodeJournal::record(const std::string& key, int status) {
  if (key.find('\n') != std::string::npos)
    throw std::invalid_argument("journal key with a newline");
  done_[key] = status;
  std::fprintf(out_, "%d %s\n", status, key.c_str());
  if (std::fflush(out_) != 0 || fdatasync(fileno(out_)) != 0) {
    throw std::runtime_error("cannot write the journal of finished episodes");
  }
}

std::vector<int> run_jobs(const std::vector<EpisodeJob>& jobs_list, unsigned jobs,
                          const std::function<void(std::size_t, std::size_t, int)>& on_done,
                          EpisodeJournal* journal) {
  std::vector<int> status(jobs_list.size(), kJobNotRun);
  std::vector<bool> to_run(jobs_list.size(), true);
  std::size_t done = 0;
  for (std::size_t i = 0; i < jobs_list.size(); ++i) {
    const EpisodeJob& job = jobs_list[i];
    const std::optional<int> kept =
        journal != nullptr && !job.key.empty() ? journal->status_of(job.key) : std::nullopt;
    if (!kept || (!job.result_file.empty() && !fs::exists(job.result_file))) continue;
    status[i] = *kept;
    to_run[i] = false;
    ++done;
    if (on_done) on_done(done, i, status[i]);
  }
  const PoolSignals signals;
  std::map<pid_t, std::size_t> running;
  std::set<pid_t> stopped;  // children this pool signalled
  std::size_t next = 0;
  int handled = 0;
  for (;;) {
    const int interrupts = InterruptGuard::count();
    if (interrupts > handled && !running.empty()) {
      if (handled == 0) {
        std::fprintf(
            stderr,
            "%s%s: interrupted: launching no more episodes, waiting for the %zu running to finish "
            "(Ctrl-C again stops them)\n",
            isatty(STDERR_FILENO) != 0 ? "\n" : "", g_program.c_str(), running.size());
      }
      if (interrupts >= 2) {
        std::fprintf(stderr, "%s: %s the %zu running episodes\n", g_program.c_str(),
                     interrupts >= 3 ? "killing" : "stopping", running.size());
        for (const auto& [pid, index] : running) {
          (void)kill(pid, interrupts >= 3 ? SIGKILL : SIGTERM);
          stopped.insert(pid);
        }
      }
    }
    handled = std::max(handled, interrupts);
    while (interrupts == 0 && next < jobs_list.size() && running.size() < std::max(1u, jobs)) {
      if (!to_run[next]) {
        ++next;
        continue;
      }
      const pid_t pid = fork();
      if (pid < 0) throw std::runtime_error("campaign: fork failed");
      if (pid == 0) exec_job(jobs_list[next], signals.old_mask());
      (void)setpgid(pid, pid);
      running[pid] = next++;
    }
    if (running.empty()) break;
    int st = 0;
    const pid_t pid = waitpid(-1, &st, WNOHANG);
    if (pid == 0 || (pid < 0 && errno == EINTR)) {
      signals.wait();
      continue;
    }
    if (pid < 0) throw std::runtime_error("campaign: waitpid failed");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const std::size_t index = it->second;
    running.erase(it);
    const bool killed = WIFSIGNALED(st) && stopped.count(pid) > 0;
    const int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    // An interrupted episode is no result: it ran short of its duration.
    if (killed || (WIFEXITED(st) && code == common::kExitInterrupted)) continue;
    status[index] = code;
    if (journal != nullptr && !jobs_list[index].key.empty())
      journal->record(jobs_list[index].key, code);
    ++done;
    if (on_done) on_done(done, index, code);
  }
  return status;
}

std::string digest(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

// The tree as text: kinds, keys and values, not where they came from.
void tree_text(const Tree& t, std::string& out) {
  switch (t.kind) {
    case Tree::Kind::kNull: out += "~"; break;
    case Tree::Kind::kScalar:
      out += (t.quoted ? "s" : "v") + std::to_string(t.text.size()) + ":" + t.text;
      break;
    case Tree::Kind::kList:
      out += "[";
      for (const Tree& item : t.items) {
        tree_text(item, out);
        out += ",";
      }
      out += "]";
      break;
    case Tree::Kind::kMap:
      out += "{";
      for (const Tree::Entry& e : t.entries) {
        out += std::to_string(e.key.size()) + ":" + e.key + "=";
        tree_text(e.value, out);
        out += ",";
      }
      out += "}";
      break;
  }
}

}  // namespace

std::string config_digest(const std::string& config_file) {
  std::string text;
  tree_text(cfg::load_with_base(config_file), text);
  return digest(text);
}

void write_resume_key(const std::string& dir, const std::string& key) {
  write_text(dir + "/resume.key", key);
}

void check_resume_key(const std::string& program, const std::string& dir, const std::string& key) {
  const std::string file = dir + "/resume.key";
  if (!fs::exists(file)) {
    throw cfg::ConfigError(program + ": --resume " + dir + ": nothing to resume there (no " + file +
                           "; a run writes it when it starts)");
  }
  std::map<std::string, std::string> there;
  std::istringstream in(read_text(file));
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) there[line.substr(0, eq)] = line.substr(eq + 1);
  }
  std::istringstream here(key);
  for (std::string line; std::getline(here, line);) {
    const std::size_t eq = line.find('=');
    const std::string name = line.substr(0, eq),
                      value = eq == std::string::npos ? "" : line.substr(eq + 1);
    const auto it = there.find(name);
    if (it == there.end() || it->second != value) {
      throw cfg::ConfigError(program + ": --resume " + dir + ": written with " +
                             (it == there.end() ? "no " + name : name + "=" + it->second) +
                             ", this command has " + name + "=" + value +
                             " (resume with the command that wrote it, or --out a new directory)");
    }
  }
}

std::string resume_command(int argc, char** argv, const std::string& out_dir) {
  std::vector<std::string> words{self_exe(), argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" || a == "--resume") {
      ++i;
    } else if (a.rfind("--out=", 0) != 0 && a.rfind("--resume=", 0) != 0) {
      words.push_back(a);
    }
  }
  words.insert(words.end(), {"--resume", out_dir});
  return shell_line(words);
}

EpisodeResult read_episode_result(const Episode& e, int exit_status,
                                  const std::string& summary_file, double target_apex_m) {
  EpisodeResult r;
  r.episode = e;
  r.exit_status = exit_status;
  // No summary, or one that cannot be read (a crashed write): an error row.
  std::optional<Summary> sum;
  try {
    sum = summary_from_json(read_text(summary_file));
  } catch (const std::exception&) {
    sum.reset();
  }
  r.end_reason = !sum                                  ? "error"
                 : sum->end_reason == EndReason::kNone ? "none"
                                                       : to_string(sum->end_reason);
  if (r.exit_status == common::kExitFault && r.end_reason == "none") r.end_reason = "fault";
  r.success = r.exit_status == common::kExitOk && r.end_reason == "none";
  if (!sum) {
    r.sim_time_s = r.time_to_end_s = r.lateral_rms_m = r.apex_mean_m = r.apex_std_m =
        r.apex_error_m = r.restitution_estimate = std::nan("");
    r.hits = 0;
    return r;
  }
  r.sim_time_s = sum->sim_time_s;
  r.time_to_end_s = sum->end_reason != EndReason::kNone ? sum->time_to_end_s : sum->sim_time_s;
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

std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                const std::vector<EpisodeResult>& rows) {
  std::uint64_t ok = 0;
  std::map<std::string, std::uint64_t> reasons;
  std::vector<double> end_fail, hits, lateral, apex_err;
  for (const EpisodeResult& r : rows) {
    if (r.success) ++ok;
    ++reasons[r.end_reason];
    if (!r.success) end_fail.push_back(r.time_to_end_s);
    hits.push_back(static_cast<double>(r.hits));
    if (std::isfinite(r.lateral_rms_m)) lateral.push_back(r.lateral_rms_m);
    if (std::isfinite(r.apex_error_m)) apex_err.push_back(r.apex_error_m);
  }
  for (auto* v : {&end_fail, &hits, &lateral, &apex_err}) std::sort(v->begin(), v->end());
  double lo = 0.0, hi = 0.0;
  wilson_interval(ok, rows.size(), 1.96, lo, hi);
  std::string out = "# Campaign " + name + "\n\n";
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "Success (juggling to the end): %llu of %zu = %.1f %% (Wilson 95 %% interval %.1f-%.1f "
      "%%)\n\n",
      static_cast<unsigned long long>(ok), rows.size(),
      rows.empty() ? 0.0 : 100.0 * static_cast<double>(ok) / static_cast<double>(rows.size()),
      100.0 * lo, 100.0 * hi);
  out += buf;
  out += "End reasons:";
  for (const auto& [reason, n] : reasons) out += " " + reason + " " + std::to_string(n) + ";";
  out +=
      "\n\n| figure | n | p5 | p25 | p50 | p75 | p95 | max |\n| --- | --- | --- | --- | --- | --- "
      "| --- | --- |\n";
  auto line = [&](const char* label, const std::vector<double>& v) {
    out += std::string("| ") + label + " | " + std::to_string(v.size());
    for (double p : {0.05, 0.25, 0.5, 0.75, 0.95, 1.0}) out += " | " + fmt(percentile_sorted(v, p));
    out += " |\n";
  };
  line("time to end, failed episodes (s)", end_fail);
  line("hits", hits);
  line("lateral RMS at hits after 10 s (m)", lateral);
  line(("apex error: distance of the mean apex from " + fmt(target_apex_m) + " m (m)").c_str(),
       apex_err);

  std::vector<const EpisodeResult*> worst;
  for (const EpisodeResult& r : rows) worst.push_back(&r);
  std::sort(worst.begin(), worst.end(), [](const EpisodeResult* a, const EpisodeResult* b) {
    if (a->success != b->success) return !a->success;
    if (a->time_to_end_s != b->time_to_end_s) return a->time_to_end_s < b->time_to_end_s;
    if (a->lateral_rms_m != b->lateral_rms_m) return a->lateral_rms_m > b->lateral_rms_m;
    return a->episode.index < b->episode.index;
  });
  worst.resize(std::min<std::size_t>(worst.size(), 5));
  out +=
      "\n## Worst episodes\n\n| episode | end | at (s) | hits | lateral RMS (m) | parameters |\n| "
      "--- | --- | --- | --- | --- | --- |\n";
  for (const EpisodeResult* r : worst) {
    std::string params;
    for (const auto& [k, v] : r->episode.sets) params += (params.empty() ? "" : ", ") + k + "=" + v;
    out += "| " + std::to_string(r->episode.index) + " | " + r->end_reason + " | " +
           fmt(r->time_to_end_s) + " | " + std::to_string(r->hits) + " | " + fmt(r->lateral_rms_m) +
           " | " + params + " |\n";
  }
  out += "\nReplay any one alone:\n\n```sh\n";
  for (const EpisodeResult* r : worst) out += r->command + "\n";
  out += "```\n";
  return out;
}

namespace {

// The base config with the campaign's `set:` entries. The loader names an error in an override
// as `--set:0:`; here it names the campaign file's line of the entry instead, found by applying
// the entries one more at a time.
cfg::Config load_with_campaign_sets(const CampaignSpec& spec,
                                    const cfg::DeploymentRegistry& deployments,
                                    const cfg::LoadOptions& load) {
  try {
    return cfg::load_config(spec.config_file, spec.sets, deployments, load);
  } catch (const cfg::ConfigError& e) {
    const std::string prefix = std::string(cfg::kOverrideFile) + ":0: ";
    const std::string what = e.what();
    if (what.rfind(prefix, 0) != 0 || spec.set_origins.size() != spec.sets.size()) throw;
    std::vector<std::string> some;
    for (std::size_t i = 0; i < spec.sets.size(); ++i) {
      some.push_back(spec.sets[i]);
      try {
        (void)cfg::load_config(spec.config_file, some, deployments, load);
      } catch (const cfg::ConfigError& ei) {
        const std::string wi = ei.what();
        cfg::fail(spec.set_origins[i], "set[" + std::to_string(i) + "]",
                  wi.rfind(prefix, 0) == 0 ? wi.substr(prefix.size()) : wi);
      }
    }
    throw;
  }
}

}  // namespace

int campaign_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  if (argc > 1 && std::string(argv[1]) == "merge") return merge_main(argc - 1, argv + 1);
  CLI::App cli{"juggler campaign: simulated episodes drawn from a campaign file (README)"};
  std::string file, out_dir, shard_text, data_dir, resume_dir;
  std::optional<std::uint64_t> episodes_opt;
  std::optional<double> duration_opt;
  unsigned jobs = common::default_jobs();
  bool quiet = false;
  cli.add_option("file", file, "campaign file (cfg/campaigns/*.yaml)")->required();
  cli.add_option("--episodes", episodes_opt, "episodes (default: the file's)")
      ->check(CLI::PositiveNumber);
  cli.add_option("--duration", duration_opt, "simulated seconds per episode (default: the file's)")
      ->check(CLI::PositiveNumber);
  common::add_jobs_option(cli, jobs);
  cli.add_option(
      "--shard", shard_text,
      "run shard K of N (episodes i with i % N == K-1); default from SLURM_ARRAY_TASK_ID/COUNT");
  cli.add_option("--out", out_dir, "output directory (default out/campaign-NAME)");
  cli.add_option("--resume", resume_dir,
                 "resume the interrupted campaign whose --out was DIR: run only the episodes it "
                 "lacks (same file and options)");
  common::add_episode_data_dir_option(cli, data_dir);
  common::add_quiet_flag(cli, quiet);
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler campaign"))
    return *status;
  if (!resume_dir.empty() && !out_dir.empty() && out_dir != resume_dir) {
    std::fprintf(stderr, "juggler campaign: --resume DIR writes into DIR; drop --out %s\n",
                 out_dir.c_str());
    return common::kExitUsage;
  }
  const bool resume = !resume_dir.empty();
  if (resume) out_dir = resume_dir;

  std::uint64_t shard_k = 1, shard_n = 1;
  if (shard_text.empty()) {
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    if (id != nullptr && count != nullptr) {
      const std::uint64_t first = min != nullptr ? std::strtoull(min, nullptr, 10) : 0;
      shard_text = std::to_string(std::strtoull(id, nullptr, 10) - first + 1) + "/" + count;
    }
  }
  if (!shard_text.empty() && !parse_shard(shard_text, shard_k, shard_n)) {
    std::fprintf(stderr, "juggler campaign: --shard: expected K/N with 1 <= K <= N, got %s\n",
                 shard_text.c_str());
    return common::kExitUsage;
  }

  CampaignSpec spec;
  cfg::Config base;
  std::vector<Episode> all;
  if (const auto status = common::load_or_usage_error([&] {
        spec = load_campaign(file);
        if (episodes_opt) spec.episodes = *episodes_opt;
        if (duration_opt) spec.duration_s = *duration_opt;
        cfg::LoadOptions load;
        load.data_dir = data_dir;
        base = load_with_campaign_sets(spec, deployments, load);
        const double centre_x = spec.has_start_center ? spec.start_center_x_m : base.law.center.x();
        const double centre_y = spec.has_start_center ? spec.start_center_y_m : base.law.center.y();
        // Every episode's config is checked before anything runs: a bad draw fails here, once.
        for (std::uint64_t i = 0; i < spec.episodes; ++i) {
          Episode e = draw_episode(spec, i, centre_x, centre_y);
          if (i % shard_n == shard_k - 1) {
            // The overrides the episode's own command line gives (episode_argv), in its order.
            std::vector<std::string> sets = episode_overrides(e, spec.sets);
            sets.push_back("seed=" + std::to_string(e.seed));
            (void)cfg::load_config(spec.config_file, sets, deployments, load);
            all.push_back(std::move(e));
          }
        }
      })) {
    return *status;
  }
  if (out_dir.empty()) out_dir = "out/campaign-" + spec.name;
  const std::string resume_line = resume_command(argc, argv, out_dir);
  if (shard_n > 1) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "/shard-%03llu-of-%03llu",
                  static_cast<unsigned long long>(shard_k),
                  static_cast<unsigned long long>(shard_n));
    out_dir += buf;
  }
  const std::string episode_dir = out_dir + "/episodes";
  const std::string exe = self_exe();
  // What makes the episodes' commands and results: a resume must match it line for line.
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.17g", spec.duration_s);
  const std::string key =
      "kind=campaign\nbinary=" + exe + "\ncampaign=" + file +
      "\ncampaign_digest=" + digest(read_text(file)) + "\nconfig=" + spec.config_file +
      "\nconfig_digest=" + config_digest(spec.config_file) + "\nname=" + spec.name +
      "\nepisodes=" + std::to_string(spec.episodes) + "\nseed=" + std::to_string(spec.seed) +
      "\nduration_s=" + duration + "\nshard=" + std::to_string(shard_k) + "/" +
      std::to_string(shard_n) + "\ndata_dir=" + data_dir + "\n";
  if (resume) {
    if (const auto status = common::load_or_usage_error(
            [&] { check_resume_key("juggler campaign", out_dir, key); })) {
      return *status;
    }
  }
  fs::create_directories(episode_dir);
  if (!resume) write_resume_key(out_dir, key);
  EpisodeJournal journal(out_dir + "/finished.txt", resume);

  auto summary_of = [&](const Episode& e) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "/%06llu", static_cast<unsigned long long>(e.index));
    return episode_dir + buf;
  };
  std::vector<EpisodeJob> jobs_list;
  std::vector<std::string> commands;
  for (const Episode& e : all) {
    EpisodeJob job;
    job.argv = episode_argv(exe, spec.config_file, spec.duration_s, e, spec.sets, data_dir);
    commands.push_back(shell_line(job.argv));
    job.argv.insert(job.argv.end(), {"--summary", summary_of(e) + ".json", "--quiet"});
    job.log_file = summary_of(e) + ".log";
    job.key = fs::path(summary_of(e)).filename().string() + " " + commands.back();
    job.result_file = summary_of(e) + ".json";
    jobs_list.push_back(std::move(job));
  }
  if (resume && !quiet) {
    std::size_t kept = 0;
    for (const EpisodeJob& job : jobs_list)
      kept += journal.status_of(job.key) && fs::exists(job.result_file) ? 1 : 0;
    std::fprintf(stderr,
                 "juggler campaign: resuming %s: %zu of %zu episodes kept, running the other %zu\n",
                 out_dir.c_str(), kept, all.size(), all.size() - kept);
  }

  const bool tty = !quiet && isatty(STDERR_FILENO) != 0;
  const std::size_t line_every = std::max<std::size_t>(1, all.size() / 10);
  std::size_t ok = 0;
  const InterruptGuard interrupts("juggler campaign");
  const std::vector<int> status = run_jobs(
      jobs_list, jobs,
      [&](std::size_t done, std::size_t, int st) {
        if (st == 0) ++ok;
        if (tty) {
          const int width = 30;
          const auto filled =
              static_cast<int>(width * static_cast<double>(done) / static_cast<double>(all.size()));
          std::fprintf(stderr, "\r  campaign %s [%s%s] %zu/%zu episodes, %zu juggling",
                       spec.name.c_str(),
                       std::string(static_cast<std::size_t>(filled), '#').c_str(),
                       std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done,
                       all.size(), ok);
        } else if (!quiet && (done % line_every == 0 || done == all.size())) {
          std::fprintf(stderr, "  campaign %s: %zu/%zu episodes, %zu juggling\n", spec.name.c_str(),
                       done, all.size(), ok);
        }
      },
      &journal);
  if (tty) std::fputc('\n', stderr);

  std::vector<EpisodeResult> rows;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (status[i] == kJobNotRun) continue;
    EpisodeResult r = read_episode_result(all[i], status[i], summary_of(all[i]) + ".json",
                                          base.law.apex_height_m);
    r.command = commands[i];
    rows.push_back(std::move(r));
  }
  Meta meta{spec.name, spec.episodes, base.law.apex_height_m};
  write_text(out_dir + "/campaign.meta", meta_text(meta));
  write_tables(out_dir, meta, rows);
  if (rows.size() < all.size()) {
    // What finished is kept (the tables above, of those episodes only, say so on their first line).
    write_text(out_dir + "/summary.md", "**Interrupted: " + std::to_string(rows.size()) + " of " +
                                            std::to_string(all.size()) +
                                            " episodes finished.** Resume: `" + resume_line +
                                            "`\n\n" + read_text(out_dir + "/summary.md"));
    std::fprintf(stderr,
                 "juggler campaign: interrupted: %zu of %zu episodes finished, kept in "
                 "%s/episodes.csv; resume with: %s\n",
                 rows.size(), all.size(), out_dir.c_str(), resume_line.c_str());
    return common::kExitInterrupted;
  }
  std::printf(
      "campaign %s: %zu of %zu episodes juggling to the end; wrote %s/episodes.csv and "
      "summary.md\n",
      spec.name.c_str(), ok, rows.size(), out_dir.c_str());
  return 0;
}

}  // namespace juggler::app
