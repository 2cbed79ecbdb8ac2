#include "juggler/tune/tune.hpp"

#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "juggler/cfg/tree.hpp"
#include "juggler/common/cli.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/common/files.hpp"
#include "juggler/episodes/fmt.hpp"
#include "juggler/episodes/pool.hpp"
#include "juggler/episodes/resume.hpp"
#include "juggler/episodes/stats.hpp"
#include "juggler/tune/cmaes.hpp"

namespace juggler::tune {
namespace {

namespace fs = std::filesystem;
using cfg::Map;
using cfg::Presence;
using cfg::Tree;
using Clock = std::chrono::steady_clock;

using episodes::fmt;

std::string duration_text(double s) {
  char buf[32];
  const auto total = static_cast<long long>(std::max(0.0, s) + 0.5);
  std::snprintf(buf, sizeof buf, "%lldm%02llds", total / 60, total % 60);
  return buf;
}

void read_episodes(Map& m, std::string_view key, TuneEpisodes& out) {
  m.section(key, [&](Map& e) {
    e.required("first", out.first, cfg::kNonNegative);
    e.required("episodes", out.episodes, cfg::closed(1, 1e6));
    e.required("duration_s", out.duration_s, cfg::up_to(1e5));
    if (const Tree* sets = e.take("sets", Presence::kOptional)) {
      if (sets->kind != Tree::Kind::kList) {
        cfg::fail(sets->origin, e.path_of("sets"),
                  "expected a list of key=value overrides, got " + cfg::describe(*sets));
      }
      for (std::size_t i = 0; i < sets->items.size(); ++i) {
        std::string s;
        cfg::convert(sets->items[i], e.path_of("sets") + "[" + std::to_string(i) + "]", s);
        if (s.find('=') == std::string::npos) {
          cfg::fail(sets->items[i].origin, e.path_of("sets"), "expected key=value, got " + s);
        }
        out.sets.push_back(s);
      }
    }
  });
}

// Box coordinate u in [0, 1] <-> gain value.
double to_value(const TuneGain& g, double u) {
  if (g.log_scale) return std::exp(std::log(g.lo) + u * (std::log(g.hi) - std::log(g.lo)));
  return g.lo + u * (g.hi - g.lo);
}
double to_unit(const TuneGain& g, double v) {
  if (g.log_scale) return (std::log(v) - std::log(g.lo)) / (std::log(g.hi) - std::log(g.lo));
  return (v - g.lo) / (g.hi - g.lo);
}

// The text of the scalar at dotted `key` in `root` ("" if absent).
std::string scalar_at(const Tree& root, const std::string& key) {
  const Tree* t = &root;
  std::size_t b = 0;
  while (t != nullptr) {
    const std::size_t dot = key.find('.', b);
    t = t->find(key.substr(b, dot == std::string::npos ? std::string::npos : dot - b));
    if (dot == std::string::npos) break;
    b = dot + 1;
  }
  return t != nullptr && t->kind == Tree::Kind::kScalar ? t->text : "";
}

// A candidate: the gains' values as the episodes' --set texts.
using Values = std::vector<std::pair<std::string, std::string>>;

Values values_of(const TuneSpec& spec, const Eigen::VectorXd& u) {
  Values v;
  for (std::size_t i = 0; i < spec.gains.size(); ++i) {
    v.emplace_back(spec.gains[i].key,
                   fmt(to_value(spec.gains[i], u[static_cast<Eigen::Index>(i)])));
  }
  return v;
}

std::vector<std::string> sets_of(const std::vector<std::string>& plant_sets, const Values& values) {
  std::vector<std::string> sets = plant_sets;
  for (const auto& [k, v] : values) sets.push_back(k + "=" + v);
  return sets;
}

struct Figures {
  std::uint64_t n = 0, ok = 0;
  double cost = 0.0, survival_mean_s = 0.0, lateral_median_m = std::nan(""),
         apex_error_median_m = std::nan("");
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t k = v.size() / 2;
  return v.size() % 2 == 1 ? v[k] : 0.5 * (v[k - 1] + v[k]);
}

Figures figures_of(const std::vector<episodes::EpisodeResult>& rows, double duration_s,
                   double target_apex_m, const TuneObjective& objective) {
  Figures f;
  std::vector<double> lateral, apex;
  for (const episodes::EpisodeResult& r : rows) {
    ++f.n;
    if (r.success) ++f.ok;
    f.cost += episode_cost(r, duration_s, target_apex_m, objective);
    f.survival_mean_s += std::min(r.time_to_end_s, duration_s);
    lateral.push_back(r.lateral_rms_m);
    apex.push_back(r.apex_error_m);
  }
  if (f.n > 0) {
    f.cost /= static_cast<double>(f.n);
    f.survival_mean_s /= static_cast<double>(f.n);
  }
  f.lateral_median_m = median(lateral);
  f.apex_error_median_m = median(apex);
  return f;
}

// Runs every (candidate, episode) pair of a batch as child processes and returns the results,
// candidate by candidate. `progress(done, total)` after each episode.
// Episodes the journal holds are not run again; one the pool did not run to its end (Ctrl-C)
// sets `interrupted`, and the batch's results are then not to be used.
struct Runner {
  std::string exe, config_file, data_dir, dir;
  double target_apex_m = 0.5;
  unsigned jobs = 1;
  episodes::EpisodeJournal* journal = nullptr;
  mutable bool interrupted = false;

  std::vector<std::vector<episodes::EpisodeResult>> run(
      const std::vector<episodes::Episode>& episodes, double duration_s,
      const std::vector<std::vector<std::string>>& candidate_sets, const std::string& tag,
      const std::function<void(std::size_t, std::size_t)>& progress) const {
    std::vector<episodes::EpisodeJob> list;
    std::vector<std::string> summaries;
    for (std::size_t c = 0; c < candidate_sets.size(); ++c) {
      for (const episodes::Episode& e : episodes) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "/%s-c%02zu-e%06llu", tag.c_str(), c,
                      static_cast<unsigned long long>(e.index));
        const std::string base = dir + buf;
        episodes::EpisodeJob job;
        job.argv =
            episodes::episode_argv(exe, config_file, duration_s, e, candidate_sets[c], data_dir);
        job.key = std::string(buf + 1) + " " + episodes::shell_line(job.argv);
        job.argv.insert(job.argv.end(), {"--summary", base + ".json", "--quiet"});
        job.log_file = base + ".log";
        job.result_file = base + ".json";
        if (journal == nullptr || !journal->status_of(job.key)) {
          std::error_code ec;
          fs::remove(base + ".json", ec);  // a stale summary must not stand in for a crashed run
        }
        list.push_back(std::move(job));
        summaries.push_back(base + ".json");
      }
    }
    const std::vector<int> status = episodes::run_jobs(
        list, jobs,
        [&](std::size_t done, std::size_t, int) {
          if (progress) progress(done, list.size());
        },
        journal);
    if (std::find(status.begin(), status.end(), episodes::kJobNotRun) != status.end())
      interrupted = true;
    std::vector<std::vector<episodes::EpisodeResult>> out(candidate_sets.size());
    std::size_t k = 0;
    for (std::size_t c = 0; c < candidate_sets.size(); ++c) {
      for (const episodes::Episode& e : episodes) {
        episodes::EpisodeResult r =
            episodes::read_episode_result(e, status[k], summaries[k], target_apex_m);
        r.command = episodes::shell_line(
            episodes::episode_argv(exe, config_file, duration_s, e, candidate_sets[c], data_dir));
        out[c].push_back(std::move(r));
        ++k;
      }
    }
    return out;
  }
};

std::string values_text(const Values& v) {
  std::string s;
  for (const auto& [k, x] : v) s += (s.empty() ? "" : " ") + k.substr(k.rfind('.') + 1) + "=" + x;
  return s;
}

}  // namespace

double episode_cost(const episodes::EpisodeResult& r, double duration_s, double target_apex_m,
                    const TuneObjective& o) {
  const double survived = r.success ? duration_s : std::clamp(r.time_to_end_s, 0.0, duration_s);
  const double survival = r.end_reason == "error" ? 1.0 : 1.0 - survived / duration_s;
  const double axis =
      std::isfinite(r.lateral_rms_m) ? std::min(1.0, r.lateral_rms_m / o.axis_scale_m) : 1.0;
  const double apex_bad = std::abs(r.apex_mean_m - target_apex_m) + r.apex_std_m;
  const double apex = std::isfinite(apex_bad) ? std::min(1.0, apex_bad / target_apex_m) : 1.0;
  return o.survival * survival + o.axis * axis + o.apex * apex;
}

std::string gains_fragment(const std::string& header, const std::string& base,
                           const Values& values) {
  // Nested by key path; keys sharing a prefix are grouped in first-seen order.
  std::vector<std::pair<std::vector<std::string>, std::string>> keys;
  for (const auto& [k, v] : values) {
    std::vector<std::string> parts;
    std::size_t b = 0;
    for (std::size_t dot; (dot = k.find('.', b)) != std::string::npos; b = dot + 1) {
      parts.push_back(k.substr(b, dot - b));
    }
    parts.push_back(k.substr(b));
    keys.emplace_back(std::move(parts), v);
  }
  std::vector<std::string> first_seen;
  for (const auto& [parts, v] : keys) {
    std::string prefix;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) prefix += parts[i] + ".";
    if (std::find(first_seen.begin(), first_seen.end(), prefix) == first_seen.end())
      first_seen.push_back(prefix);
  }
  std::stable_sort(keys.begin(), keys.end(), [&](const auto& a, const auto& b) {
    auto rank = [&](const std::vector<std::string>& parts) {
      std::string prefix;
      for (std::size_t i = 0; i + 1 < parts.size(); ++i) prefix += parts[i] + ".";
      return std::find(first_seen.begin(), first_seen.end(), prefix) - first_seen.begin();
    };
    return rank(a.first) < rank(b.first);
  });
  std::string out = header;
  out += "base: " + base + "\n";
  std::vector<std::string> open;
  for (const auto& [parts, v] : keys) {
    std::size_t common = 0;
    while (common < open.size() && common + 1 < parts.size() && open[common] == parts[common])
      ++common;
    open.resize(common);
    for (std::size_t i = common; i + 1 < parts.size(); ++i) {
      out += std::string(2 * i, ' ') + parts[i] + ":\n";
      open.push_back(parts[i]);
    }
    out += std::string(2 * (parts.size() - 1), ' ') + parts.back() + ": " + v + "\n";
  }
  return out;
}

TuneSpec load_tune(const std::string& file, const cfg::DeploymentRegistry& deployments,
                   const std::string& data_dir) {
  TuneSpec spec;
  spec.file = file;
  const Tree root = cfg::read_yaml(file, cfg::Origin{file, 0}, "tune");
  Map m(root, "");
  m.required("name", spec.name);
  std::string campaign;
  m.required("campaign", campaign);
  const cfg::Origin campaign_at = m.where("campaign");
  const fs::path campaign_path = fs::path(file).parent_path() / campaign;
  if (!fs::exists(campaign_path)) {
    cfg::fail(campaign_at, "campaign",
              "expected a campaign file, got " + campaign + " (no such file)");
  }
  spec.campaign = episodes::load_campaign(campaign_path.string());
  m.optional("seed", spec.seed, cfg::kNonNegative);
  read_episodes(m, "train", spec.train);
  read_episodes(m, "validate", spec.validate);
  // The campaign's own fixed overrides (its `set:`) hold for every episode, before the plant's.
  spec.train.sets.insert(spec.train.sets.begin(), spec.campaign.sets.begin(),
                         spec.campaign.sets.end());
  spec.validate.sets.insert(spec.validate.sets.begin(), spec.campaign.sets.begin(),
                            spec.campaign.sets.end());
  m.section("cmaes", [&](Map& c) {
    c.optional("population", spec.population, cfg::closed(0, 1000));
    c.required("generations", spec.generations, cfg::closed(1, 10000));
    c.optional("sigma0", spec.sigma0, cfg::closed(0.01, 1.0));
  });
  m.section("objective", [&](Map& o) {
    o.optional("survival", spec.objective.survival, cfg::kNonNegative);
    o.optional("axis", spec.objective.axis, cfg::kNonNegative);
    o.optional("apex", spec.objective.apex, cfg::kNonNegative);
    o.optional("axis_scale_m", spec.objective.axis_scale_m, cfg::up_to(10.0));
  });
  const Tree* gains = m.take("gains", Presence::kRequired);
  m.done();
  if (gains == nullptr || gains->kind != Tree::Kind::kMap || gains->entries.empty()) {
    cfg::fail(gains != nullptr ? gains->origin : cfg::Origin{file, 0}, "gains",
              "expected a map of gains (Kp: {bounds: [lo, hi], start: x}), got " +
                  (gains != nullptr ? cfg::describe(*gains) : std::string("nothing")));
  }
  cfg::LoadOptions load;
  load.data_dir = data_dir;
  std::set<std::string> seen;
  for (const Tree::Entry& entry : gains->entries) {
    TuneGain g;
    g.key = entry.key.find('.') == std::string::npos ? "law." + entry.key : entry.key;
    const std::string path = "gains." + entry.key;
    if (!seen.insert(g.key).second)
      cfg::fail(entry.value.origin, path, "expected each gain once, got " + g.key + " twice");
    if (g.key.rfind("law.", 0) != 0 && g.key.rfind("estimator.", 0) != 0) {
      cfg::fail(entry.value.origin, path, "expected a gain of law or estimator, got " + g.key);
    }
    if (entry.value.kind != Tree::Kind::kMap) {
      cfg::fail(entry.value.origin, path,
                "expected {bounds: [lo, hi], start: x}, got " + cfg::describe(entry.value));
    }
    Map gm(entry.value, path);
    const Tree* bounds = gm.take("bounds", Presence::kRequired);
    gm.required("start", g.start);
    std::string scale = "linear";
    gm.optional("scale", scale);
    gm.done();
    const std::vector<Tree>& b = cfg::expect_list(*bounds, path + ".bounds", 2, "numbers [lo, hi]");
    cfg::convert(b[0], path + ".bounds[0]", g.lo, cfg::kAnyValue);
    cfg::convert(b[1], path + ".bounds[1]", g.hi, cfg::kAnyValue);
    if (!(g.lo < g.hi)) {
      cfg::fail(bounds->origin, path + ".bounds",
                "expected [lo, hi] with lo < hi, got [" + cfg::number_text(g.lo) + ", " +
                    cfg::number_text(g.hi) + "]");
    }
    if (g.start < g.lo || g.start > g.hi) {
      cfg::fail(gm.where("start"), path + ".start",
                "expected a number in the bounds [" + cfg::number_text(g.lo) + ", " +
                    cfg::number_text(g.hi) + "], got " + cfg::number_text(g.start));
    }
    if (scale != "linear" && scale != "log")
      cfg::fail(gm.where("scale"), path + ".scale", "expected linear or log, got " + scale);
    g.log_scale = scale == "log";
    if (g.log_scale && !(g.lo > 0.0)) {
      cfg::fail(bounds->origin, path + ".bounds",
                "expected lo > 0 for scale: log, got " + cfg::number_text(g.lo));
    }
    // The gain must be a numeric key of the config, and both bounds must load.
    for (double v : {g.lo, g.hi, g.start}) {
      try {
        (void)cfg::load_config(spec.campaign.config_file, {g.key + "=" + fmt(v)}, deployments,
                               load);
      } catch (const cfg::ConfigError& e) {
        cfg::fail(
            entry.value.origin, path,
            std::string("not a tunable gain of ") + spec.campaign.config_file + ": " + e.what());
      }
    }
    spec.gains.push_back(g);
  }
  // Held out means disjoint, by index and by seed.
  const auto& t = spec.train;
  const auto& v = spec.validate;
  if (t.first < v.first + v.episodes && v.first < t.first + t.episodes) {
    cfg::fail(m.where("validate"), "validate",
              "expected held-out episodes disjoint from train's [" + std::to_string(t.first) +
                  ", " + std::to_string(t.first + t.episodes) + "), got [" +
                  std::to_string(v.first) + ", " + std::to_string(v.first + v.episodes) + ")");
  }
  std::set<std::uint64_t> train_seeds;
  for (std::uint64_t i = t.first; i < t.first + t.episodes; ++i)
    train_seeds.insert(episodes::draw_episode(spec.campaign, i, 0, 0).seed);
  for (std::uint64_t i = v.first; i < v.first + v.episodes; ++i) {
    if (train_seeds.count(episodes::draw_episode(spec.campaign, i, 0, 0).seed) != 0) {
      cfg::fail(m.where("validate"), "validate",
                "expected held-out seeds disjoint from train's, got episode " + std::to_string(i) +
                    "'s seed in both");
    }
  }
  for (const TuneEpisodes* e : {&spec.train, &spec.validate}) {
    try {
      (void)cfg::load_config(spec.campaign.config_file, e->sets, deployments, load);
    } catch (const cfg::ConfigError& err) {
      cfg::fail(m.where(e == &spec.train ? "train" : "validate"),
                e == &spec.train ? "train.sets" : "validate.sets", err.what());
    }
  }
  return spec;
}

namespace {

// The tune's state after a generation (DIR/state.txt, written whole each generation): the
// counts, the best gains so far, the start's objective, the time spent, and the optimiser's own
// state (Cmaes::state()); doubles as hex floats, so a resume continues exactly.
struct TuneState {
  int generation = 0;
  std::size_t evaluations = 0, episodes_done = 0;
  double best_cost = 0.0, start_cost = 0.0, elapsed_s = 0.0;
  Values best;
  std::string cmaes;
};

std::string hex(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

std::string state_text(const TuneState& t) {
  std::string out =
      "# juggler tune: the search after generation " + std::to_string(t.generation) +
      " (juggler tune FILE --resume DIR continues from here)\ngeneration=" +
      std::to_string(t.generation) + "\nevaluations=" + std::to_string(t.evaluations) +
      "\nepisodes_done=" + std::to_string(t.episodes_done) + "\nbest_cost=" + hex(t.best_cost) +
      "\nstart_cost=" + hex(t.start_cost) + "\nelapsed_s=" + hex(t.elapsed_s) + "\n";
  for (const auto& [k, v] : t.best) out += "best." + k + "=" + v + "\n";
  return out + t.cmaes;
}

// Throws std::runtime_error naming the file and what is wrong.
TuneState parse_state(const std::string& file, const TuneSpec& spec) {
  const std::string text = common::read_text(file);
  std::map<std::string, std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos && line[0] != '#') lines[line.substr(0, eq)] = line.substr(eq + 1);
  }
  auto field = [&](const std::string& name) {
    const auto it = lines.find(name);
    if (it == lines.end()) throw std::runtime_error(file + ": no " + name + " line");
    return it->second;
  };
  TuneState t;
  try {
    t.generation = std::stoi(field("generation"));
    t.evaluations = std::stoull(field("evaluations"));
    t.episodes_done = std::stoull(field("episodes_done"));
    t.best_cost = std::strtod(field("best_cost").c_str(), nullptr);
    t.start_cost = std::strtod(field("start_cost").c_str(), nullptr);
    t.elapsed_s = std::strtod(field("elapsed_s").c_str(), nullptr);
  } catch (const std::logic_error&) {
    throw std::runtime_error(file + ": a count is not a number");
  }
  for (const TuneGain& g : spec.gains) t.best.emplace_back(g.key, field("best." + g.key));
  t.cmaes = text.substr(std::min(text.size(), text.find("cmaes.")));
  return t;
}

// `text` into `file` through a temporary and a rename: a kill never leaves half a file.
void write_whole(const std::string& file, const std::string& text) {
  common::write_text(file + ".tmp", text);
  fs::rename(file + ".tmp", file);
}

}  // namespace

namespace {

// The command line of `juggler tune`.
struct TuneOptions {
  std::string file, out_dir, data_dir, resume_dir;
  std::optional<int> generations, population;
  std::optional<std::uint64_t> seed;
  unsigned jobs = common::default_jobs();
  bool quiet = false;
  [[nodiscard]] bool resume() const { return !resume_dir.empty(); }
};

// Nothing when the tune goes on, else its exit status.
std::optional<int> parse_tune_options(int argc, char** argv, TuneOptions& o) {
  CLI::App cli{"juggler tune: tune the law's gains with CMA-ES over campaign episodes (README)"};
  cli.add_option("file", o.file, "tune file (cfg/tune/*.yaml)")->required();
  cli.add_option("--out", o.out_dir, "output directory (default out/tune-NAME)");
  cli.add_option("--resume", o.resume_dir,
                 "resume the interrupted tune whose --out was DIR from its last generation (same "
                 "file and options)");
  cli.add_option("--generations", o.generations, "CMA-ES generations (default: the file's)")
      ->check(CLI::PositiveNumber);
  cli.add_option("--population", o.population, "CMA-ES population (default: the file's)")
      ->check(CLI::Range(2, 1000));
  cli.add_option("--seed", o.seed, "CMA-ES seed (default: the file's)");
  common::add_jobs_option(cli, o.jobs);
  common::add_episode_data_dir_option(cli, o.data_dir);
  common::add_quiet_flag(cli, o.quiet);
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler tune"))
    return status;
  if (o.resume() && !o.out_dir.empty() && o.out_dir != o.resume_dir) {
    std::fprintf(stderr, "juggler tune: --resume DIR writes into DIR; drop --out %s\n",
                 o.out_dir.c_str());
    return common::kExitUsage;
  }
  if (o.resume()) o.out_dir = o.resume_dir;
  return std::nullopt;
}

// One tune, in the order it runs: the start point (or the state a resume starts from), the
// generations, the gains' fragments, the validation on held-out episodes and its report. Each
// step that runs episodes returns the exit status when it was interrupted.
class TuneRun {
 public:
  TuneRun(const TuneSpec& spec, const cfg::Config& base, const TuneOptions& o,
          const std::string& resume_line, const std::string& exe)
      : spec_(spec),
        o_(o),
        resume_line_(resume_line),
        target_(base.law.apex_height_m),
        journal_(o.out_dir + "/finished.txt", o.resume()),
        runner_{exe,        spec.campaign.config_file,
                o.data_dir, o.out_dir + "/episodes",
                target_,    o.jobs,
                &journal_},
        train_(episodes_of(base, spec.train)),
        held_out_(episodes_of(base, spec.validate)),
        tty_(!o.quiet && isatty(STDERR_FILENO) != 0),
        t0_(Clock::now()),
        es_(start_point(spec), spec.sigma0, spec.population, spec.seed),
        per_gen_(static_cast<std::size_t>(es_.population()) * train_.size()),
        total_episodes_(train_.size() + per_gen_ * static_cast<std::size_t>(spec.generations)),
        base_path_(fragment_base_path(spec, o.out_dir)),
        progress_file_(o.out_dir + "/progress.csv"),
        state_file_(o.out_dir + "/state.txt") {
    progress_csv_ =
        "generation,evaluations,episodes,best_cost,generation_best,generation_median,sigma,"
        "elapsed_s";
    for (const TuneGain& g : spec_.gains) progress_csv_ += "," + g.key;
    progress_csv_ += "\n";
    for (const TuneGain& g : spec_.gains) start_values_.emplace_back(g.key, fmt(g.start));
    best_ = start_values_;
  }

  /// The start point evaluated like a candidate, or a resume's state restored.
  std::optional<int> start() {
    if (o_.resume() && fs::exists(state_file_)) return restore();
    // The tuned gains must beat the start on training to replace it.
    const auto start_rows =
        runner_.run(train_, spec_.train.duration_s, {sets_of(spec_.train.sets, start_values_)},
                    "g000", live("start point"));
    if (runner_.interrupted) return interrupted("the start point's evaluation");
    start_cost_ = best_cost_ =
        figures_of(start_rows[0], spec_.train.duration_s, target_, spec_.objective).cost;
    episodes_done_ += train_.size();
    ++evaluations_;
    log_generation(0, best_cost_, best_cost_);
    return std::nullopt;
  }

  /// The generations after the start (or the resumed one).
  std::optional<int> search() {
    for (int gen = done_generations_ + 1; gen <= spec_.generations; ++gen) {
      const std::vector<Eigen::VectorXd>& points = es_.ask();
      std::vector<Values> candidates;
      std::vector<std::vector<std::string>> sets;
      for (const Eigen::VectorXd& u : points) {
        candidates.push_back(values_of(spec_, u));
        sets.push_back(sets_of(spec_.train.sets, candidates.back()));
      }
      char tag[16];
      std::snprintf(tag, sizeof tag, "g%03d", gen);
      const std::string what =
          "generation " + std::to_string(gen) + "/" + std::to_string(spec_.generations);
      const auto rows = runner_.run(train_, spec_.train.duration_s, sets, tag, live(what));
      if (runner_.interrupted) return interrupted(what);
      std::vector<double> costs;
      for (std::size_t c = 0; c < rows.size(); ++c) {
        costs.push_back(figures_of(rows[c], spec_.train.duration_s, target_, spec_.objective).cost);
        if (costs.back() < best_cost_) {
          best_cost_ = costs.back();
          best_ = candidates[c];
        }
      }
      es_.tell(costs);
      evaluations_ += rows.size();
      episodes_done_ += per_gen_;
      log_generation(gen, *std::min_element(costs.begin(), costs.end()), median(costs));
    }
    common::write_text(progress_file_, progress_csv_);
    search_s_ = elapsed();
    return std::nullopt;
  }

  /// tuned.yaml and start.yaml.
  void write_fragments() const {
    const std::string header =
        "# Written by `juggler tune " + o_.file + "` (" + spec_.name + ", seed " +
        std::to_string(spec_.seed) + ", " + std::to_string(spec_.generations) + " generations of " +
        std::to_string(es_.population()) + "): training objective " + fmt(best_cost_, "%.4f") +
        ".\n# Chain it with `base:` or load it as it is (`juggler "
        "--config FILE`).\n";
    common::write_text(o_.out_dir + "/tuned.yaml", gains_fragment(header, base_path_, best_));
    common::write_text(o_.out_dir + "/start.yaml",
                       gains_fragment("# The start point of `juggler tune " + o_.file + "` (" +
                                          spec_.name + ").\n",
                                      base_path_, start_values_));
  }

  /// The held-out episodes with the validation plant: start, tuned, and the config's own gains
  /// when they differ from the start.
  std::optional<int> validate() {
    Values shipped;
    const Tree config_tree = cfg::load_with_base(spec_.campaign.config_file);
    for (const TuneGain& g : spec_.gains)
      shipped.emplace_back(g.key, scalar_at(config_tree, g.key));
    validated_ = {{"start", start_values_}, {"tuned", best_}};
    bool shipped_differs = false;
    for (std::size_t i = 0; i < shipped.size(); ++i) {
      if (shipped[i].second.empty() ||
          std::abs(std::stod(shipped[i].second) - spec_.gains[i].start) > 1e-12)
        shipped_differs = true;
    }
    if (shipped_differs) validated_.emplace_back("shipped", shipped);
    std::vector<std::vector<std::string>> vsets;
    for (const auto& [label, values] : validated_)
      vsets.push_back(sets_of(spec_.validate.sets, values));
    if (!o_.quiet) {
      std::fprintf(
          stderr, "  tune %s: validating %zu configurations on %zu held-out episodes of %g s\n",
          spec_.name.c_str(), validated_.size(), held_out_.size(), spec_.validate.duration_s);
    }
    validation_rows_ =
        runner_.run(held_out_, spec_.validate.duration_s, vsets, "validate", live("validation"));
    if (runner_.interrupted) return interrupted("validation");
    if (tty_) std::fputc('\n', stderr);
    return std::nullopt;
  }

  /// validation.csv, validation.md (also printed) and each configuration's episode table.
  void report() const {
    const double total_s = elapsed();
    std::string csv =
        "configuration,episodes,successes,success_rate,wilson_lo,wilson_hi,survival_mean_s,"
        "lateral_rms_median_m,apex_error_median_m,objective";
    for (const TuneGain& g : spec_.gains) csv += "," + g.key;
    csv += "\n";
    std::string md = report_header(total_s);
    for (std::size_t c = 0; c < validated_.size(); ++c) {
      const auto& [label, values] = validated_[c];
      const Figures f =
          figures_of(validation_rows_[c], spec_.validate.duration_s, target_, spec_.objective);
      double lo = 0.0, hi = 0.0;
      episodes::wilson_interval(f.ok, f.n, 1.96, lo, hi);
      const double rate = f.n > 0 ? static_cast<double>(f.ok) / static_cast<double>(f.n) : 0.0;
      csv += label + "," + std::to_string(f.n) + "," + std::to_string(f.ok) + "," + fmt(rate) +
             "," + fmt(lo) + "," + fmt(hi) + "," + fmt(f.survival_mean_s) + "," +
             fmt(f.lateral_median_m) + "," + fmt(f.apex_error_median_m) + "," + fmt(f.cost);
      for (const auto& [k, v] : values) csv += "," + v;
      csv += "\n";
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "| %s | %llu/%llu = %.1f %% | %.1f-%.1f %% | %.2f | %s | %s | %.4f |",
                    label.c_str(), static_cast<unsigned long long>(f.ok),
                    static_cast<unsigned long long>(f.n), 100.0 * rate, 100.0 * lo, 100.0 * hi,
                    f.survival_mean_s, fmt(f.lateral_median_m, "%.4f").c_str(),
                    fmt(f.apex_error_median_m, "%.4f").c_str(), f.cost);
      md += buf;
      for (const auto& [k, v] : values) md += " " + v + " |";
      md += "\n";
      fs::create_directories(o_.out_dir + "/validate-" + label);
      common::write_text(o_.out_dir + "/validate-" + label + "/episodes.csv",
                         episodes::episodes_csv(validation_rows_[c]));
    }
    md +=
        "\nThe tuned gains: `tuned.yaml`; per-episode tables with replay commands: "
        "`validate-*/episodes.csv`; the search: "
        "`progress.csv`.\n";
    common::write_text(o_.out_dir + "/validation.csv", csv);
    common::write_text(o_.out_dir + "/validation.md", md);
    std::printf("%s", md.c_str());
    std::printf(
        "tune %s: wrote %s/tuned.yaml, validation.md, validation.csv, progress.csv (%s in all)\n",
        spec_.name.c_str(), o_.out_dir.c_str(), duration_text(total_s).c_str());
  }

 private:
  std::vector<episodes::Episode> episodes_of(const cfg::Config& base,
                                             const TuneEpisodes& set) const {
    std::vector<episodes::Episode> v;
    const episodes::CampaignSpec& c = spec_.campaign;
    for (std::uint64_t i = set.first; i < set.first + set.episodes; ++i) {
      v.push_back(episodes::draw_episode(
          c, i, c.has_start_center ? c.start_center_x_m : base.law.center.x(),
          c.has_start_center ? c.start_center_y_m : base.law.center.y()));
    }
    return v;
  }

  static Eigen::VectorXd start_point(const TuneSpec& spec) {
    Eigen::VectorXd x0(static_cast<Eigen::Index>(spec.gains.size()));
    for (std::size_t i = 0; i < spec.gains.size(); ++i)
      x0[static_cast<Eigen::Index>(i)] = to_unit(spec.gains[i], spec.gains[i].start);
    return x0;
  }

  // The fragments' `base:`: relative when the output sits near the config (out/ of the
  // checkout), else absolute, so the start configuration loads alone too.
  static std::string fragment_base_path(const TuneSpec& spec, const std::string& out_dir) {
    std::error_code ec;
    const std::string rel =
        fs::relative(spec.campaign.config_file, fs::absolute(out_dir), ec).string();
    const bool near = !ec && !rel.empty() && rel.rfind("../../../", 0) != 0;
    return near ? rel : spec.campaign.config_file;
  }

  double elapsed() const {
    return elapsed_before_ + std::chrono::duration<double>(Clock::now() - t0_).count();
  }

  std::function<void(std::size_t, std::size_t)> live(const std::string& what) const {
    return [this, what](std::size_t done, std::size_t total) {
      if (!tty_) return;
      std::fprintf(stderr, "\r  tune %s: %s, episode %zu/%zu   ", spec_.name.c_str(), what.c_str(),
                   done, total);
    };
  }

  int interrupted(const std::string& where) const {
    if (tty_) std::fputc('\n', stderr);
    std::fprintf(
        stderr,
        "juggler tune: interrupted in %s: its finished episodes are kept, the search as of %s in "
        "%s; resume with: %s\n",
        where.c_str(),
        done_generations_ < 0 ? "its start"
                              : ("generation " + std::to_string(done_generations_)).c_str(),
        done_generations_ < 0 ? o_.out_dir.c_str() : state_file_.c_str(), resume_line_.c_str());
    return common::kExitInterrupted;
  }

  // Each generation: the progress, the best gains so far and the whole search state, the state
  // last (a resume starts from the generation it names).
  void log_generation(int gen, double gen_best, double gen_median) {
    progress_csv_ += std::to_string(gen) + "," + std::to_string(evaluations_) + "," +
                     std::to_string(episodes_done_) + "," + fmt(best_cost_) + "," + fmt(gen_best) +
                     "," + fmt(gen_median) + "," + fmt(es_.sigma()) + "," + fmt(elapsed(), "%.1f");
    for (const auto& [k, v] : best_) progress_csv_ += "," + v;
    progress_csv_ += "\n";
    write_whole(progress_file_, progress_csv_);
    write_whole(o_.out_dir + "/best.yaml",
                gains_fragment("# The best gains of `juggler tune " + o_.file + "` (" + spec_.name +
                                   ") after generation " + std::to_string(gen) + " of " +
                                   std::to_string(spec_.generations) + ": training objective " +
                                   fmt(best_cost_, "%.4f") + ".\n",
                               base_path_, best_));
    write_whole(state_file_, state_text({gen, evaluations_, episodes_done_, best_cost_, start_cost_,
                                         elapsed(), best_, es_.state()}));
    done_generations_ = gen;
    if (o_.quiet) return;
    const double eta = elapsed() / static_cast<double>(episodes_done_) *
                       static_cast<double>(total_episodes_ - episodes_done_);
    std::fprintf(stderr,
                 "%s  tune %s: generation %d/%d, %zu evaluations (%zu episodes), best %.4f (this "
                 "generation %.4f), "
                 "sigma %.3f, elapsed %s, search ETA %s\n    best: %s\n",
                 tty_ ? "\r" : "", spec_.name.c_str(), gen, spec_.generations, evaluations_,
                 episodes_done_, best_cost_, gen_best, es_.sigma(),
                 duration_text(elapsed()).c_str(), duration_text(eta).c_str(),
                 values_text(best_).c_str());
  }

  // From the last generation written: the optimiser exactly as it was, the progress rows up to
  // it.
  std::optional<int> restore() {
    try {
      const TuneState t = parse_state(state_file_, spec_);
      es_.restore(t.cmaes);
      std::istringstream in(common::read_text(progress_file_));
      std::string kept, line;
      for (int row = 0; row < t.generation + 2 && std::getline(in, line); ++row)
        kept += line + "\n";
      if (std::count(kept.begin(), kept.end(), '\n') != t.generation + 2) {
        throw std::runtime_error(progress_file_ + " has fewer rows than " + state_file_ +
                                 "'s generation " + std::to_string(t.generation));
      }
      progress_csv_ = kept;
      done_generations_ = t.generation;
      evaluations_ = t.evaluations;
      episodes_done_ = t.episodes_done;
      best_cost_ = t.best_cost;
      start_cost_ = t.start_cost;
      best_ = t.best;
      elapsed_before_ = t.elapsed_s;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "juggler tune: --resume %s: %s\n", o_.out_dir.c_str(), e.what());
      return common::kExitFault;
    }
    if (!o_.quiet) {
      std::fprintf(stderr, "juggler tune: resuming %s after generation %d of %d\n",
                   o_.out_dir.c_str(), done_generations_, spec_.generations);
    }
    return std::nullopt;
  }

  std::string report_header(double total_s) const {
    std::string md = "# Tuning " + spec_.name + "\n\n";
    md += "`juggler tune " + o_.file + "`: " + std::to_string(spec_.gains.size()) +
          " gains, CMA-ES seed " + std::to_string(spec_.seed) + ", population " +
          std::to_string(es_.population()) + ", " + std::to_string(spec_.generations) +
          " generations, " + std::to_string(evaluations_) + " evaluations of " +
          std::to_string(train_.size()) + " training episodes (" + fmt(spec_.train.duration_s) +
          " s each";
    for (const std::string& s : spec_.train.sets) md += ", " + s;
    md += ") in " + duration_text(search_s_) + "; validation in " +
          duration_text(total_s - search_s_) + " with " + std::to_string(o_.jobs) + " jobs.\n\n";
    md += "Training objective: start " + fmt(start_cost_, "%.4f") + ", tuned " +
          fmt(best_cost_, "%.4f") + " (lower is better).\n\n";
    md += "Held-out episodes " + std::to_string(spec_.validate.first) + "-" +
          std::to_string(spec_.validate.first + spec_.validate.episodes - 1) + " of campaign " +
          spec_.campaign.name + ", " + fmt(spec_.validate.duration_s) + " s each";
    for (const std::string& s : spec_.validate.sets) md += ", " + s;
    if (spec_.validate.sets.empty())
      md += ", the full plant of " + fs::path(spec_.campaign.config_file).filename().string();
    md +=
        ":\n\n| configuration | success | Wilson 95 % | survival mean (s) | lateral RMS median "
        "(m) | apex error median (m) | objective |";
    for (const TuneGain& g : spec_.gains) md += " " + g.key.substr(g.key.rfind('.') + 1) + " |";
    md += "\n| --- | --- | --- | --- | --- | --- | --- |";
    for (std::size_t i = 0; i < spec_.gains.size(); ++i) md += " --- |";
    md += "\n";
    return md;
  }

  const TuneSpec& spec_;
  const TuneOptions& o_;
  const std::string resume_line_;
  const double target_;
  episodes::EpisodeJournal journal_;
  Runner runner_;
  const std::vector<episodes::Episode> train_, held_out_;
  const bool tty_;
  const Clock::time_point t0_;
  double elapsed_before_ = 0.0;  // in the runs this one resumes
  Cmaes es_;
  const std::size_t per_gen_, total_episodes_;
  const std::string base_path_, progress_file_, state_file_;
  std::string progress_csv_;
  std::size_t episodes_done_ = 0, evaluations_ = 0;
  int done_generations_ = -1;  // the last generation whose state is written
  Values start_values_, best_;
  double best_cost_ = 0.0, start_cost_ = 0.0, search_s_ = 0.0;
  std::vector<std::pair<std::string, Values>> validated_;
  std::vector<std::vector<episodes::EpisodeResult>> validation_rows_;
};

}  // namespace

int tune_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  TuneOptions o;
  if (const auto status = parse_tune_options(argc, argv, o)) return *status;
  TuneSpec spec;
  cfg::Config base;
  if (const auto status = common::load_or_usage_error([&] {
        spec = load_tune(o.file, deployments, o.data_dir);
        if (o.generations) spec.generations = *o.generations;
        if (o.population) spec.population = *o.population;
        if (o.seed) spec.seed = *o.seed;
        cfg::LoadOptions load;
        load.data_dir = o.data_dir;
        base = cfg::load_config(spec.campaign.config_file, spec.campaign.sets, deployments, load);
      })) {
    return *status;
  }
  if (o.out_dir.empty()) o.out_dir = "out/tune-" + spec.name;
  const std::string resume_line = episodes::resume_command(argc, argv, o.out_dir);
  const std::string exe = episodes::self_exe();
  // What makes the search and its episodes: a resume must match it line for line.
  const std::string key =
      "kind=tune\nbinary=" + exe + "\ntune=" + o.file +
      "\ntune_digest=" + episodes::digest(common::read_text(o.file)) +
      "\ncampaign=" + spec.campaign.file +
      "\ncampaign_digest=" + episodes::digest(common::read_text(spec.campaign.file)) +
      "\nconfig=" + spec.campaign.config_file +
      "\nconfig_digest=" + episodes::config_digest(spec.campaign.config_file) +
      "\ngenerations=" + std::to_string(spec.generations) +
      "\npopulation=" + std::to_string(spec.population) + "\nseed=" + std::to_string(spec.seed) +
      "\ndata_dir=" + o.data_dir + "\n";
  if (o.resume()) {
    if (const auto status = common::load_or_usage_error(
            [&] { episodes::check_resume_key("juggler tune", o.out_dir, key); }))
      return *status;
  }
  fs::create_directories(o.out_dir + "/episodes");
  if (!o.resume()) episodes::write_resume_key(o.out_dir, key);
  const episodes::InterruptGuard interrupts("juggler tune");
  TuneRun run(spec, base, o, resume_line, exe);
  if (const auto status = run.start()) return *status;
  if (const auto status = run.search()) return *status;
  run.write_fragments();
  if (const auto status = run.validate()) return *status;
  run.report();
  return common::kExitOk;
}

}  // namespace juggler::tune
