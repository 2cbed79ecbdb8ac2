#include "juggler/episodes/campaign.hpp"

#include <unistd.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/common/cli.hpp"
#include "juggler/common/files.hpp"
#include "juggler/core/reach.hpp"
#include "juggler/episodes/draws.hpp"
#include "juggler/episodes/fmt.hpp"
#include "juggler/episodes/pool.hpp"
#include "juggler/episodes/resume.hpp"
#include "juggler/episodes/spec.hpp"
#include "juggler/episodes/stats.hpp"
#include "juggler/episodes/table.hpp"

namespace juggler::episodes {
namespace {

namespace fs = std::filesystem;

struct Meta {
  std::string name;
  std::uint64_t episodes = 0;
  double target_apex_m = 0.5;
  ReachBands reach;  ///< the paddle's reach from the robot model (0: unknown)
};

std::string meta_text(const Meta& m) {
  return "name=" + m.name + "\nepisodes=" + std::to_string(m.episodes) +
         "\ntarget_apex_m=" + fmt(m.target_apex_m) + "\nreach_centre_m=" + fmt(m.reach.centre_m) +
         "\nreach_rim_m=" + fmt(m.reach.rim_m) + "\n";
}

Meta read_meta(const std::string& dir) {
  Meta m;
  std::istringstream in(common::read_text(dir + "/campaign.meta"));
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "name") m.name = v;
    if (k == "episodes") m.episodes = std::stoull(v);
    if (k == "target_apex_m") m.target_apex_m = std::stod(v);
    if (k == "reach_centre_m") m.reach.centre_m = std::stod(v);
    if (k == "reach_rim_m") m.reach.rim_m = std::stod(v);
  }
  return m;
}

// Writes the table and the summary of a complete campaign into `dir`.
void write_tables(const std::string& dir, const Meta& meta, std::vector<EpisodeResult> rows) {
  std::sort(rows.begin(), rows.end(), [](const EpisodeResult& a, const EpisodeResult& b) {
    return a.episode.index < b.episode.index;
  });
  common::write_text(dir + "/episodes.csv", episodes_csv(rows));
  common::write_text(dir + "/summary.md",
                     campaign_summary_md(meta.name, meta.target_apex_m, rows, meta.reach));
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
      for (EpisodeResult& r : parse_episodes_csv(common::read_text(file), file))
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
    common::write_text(out_dir + "/campaign.meta", meta_text(meta));
    write_tables(out_dir, meta, rows);
    std::printf("merged %zu episodes of %s from %zu shards into %s/episodes.csv and summary.md\n",
                rows.size(), meta.name.c_str(), shards.size(), out_dir.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler %s\n", e.what());
    return common::kExitFault;
  }
}

}  // namespace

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

namespace {

// The command line of `juggler campaign` (not `merge`).
struct CampaignOptions {
  std::string file, out_dir, data_dir, resume_dir;
  std::optional<std::uint64_t> episodes;
  std::optional<double> duration_s;
  std::uint64_t shard_k = 1, shard_n = 1;
  unsigned jobs = common::default_jobs();
  bool quiet = false;
  [[nodiscard]] bool resume() const { return !resume_dir.empty(); }
};

// Nothing when the campaign goes on, else its exit status. The shard defaults to Slurm's array
// task.
std::optional<int> parse_campaign_options(int argc, char** argv, CampaignOptions& o) {
  CLI::App cli{"juggler campaign: simulated episodes drawn from a campaign file (README)"};
  std::string shard_text;
  cli.add_option("file", o.file, "campaign file (cfg/campaigns/*.yaml)")->required();
  cli.add_option("--episodes", o.episodes, "episodes (default: the file's)")
      ->check(CLI::PositiveNumber);
  cli.add_option("--duration", o.duration_s, "simulated seconds per episode (default: the file's)")
      ->check(CLI::PositiveNumber);
  common::add_jobs_option(cli, o.jobs);
  cli.add_option(
      "--shard", shard_text,
      "run shard K of N (episodes i with i % N == K-1); default from SLURM_ARRAY_TASK_ID/COUNT");
  cli.add_option("--out", o.out_dir, "output directory (default out/campaign-NAME)");
  cli.add_option("--resume", o.resume_dir,
                 "resume the interrupted campaign whose --out was DIR: run only the episodes it "
                 "lacks (same file and options)");
  common::add_episode_data_dir_option(cli, o.data_dir);
  common::add_quiet_flag(cli, o.quiet);
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler campaign"))
    return status;
  if (o.resume() && !o.out_dir.empty() && o.out_dir != o.resume_dir) {
    std::fprintf(stderr, "juggler campaign: --resume DIR writes into DIR; drop --out %s\n",
                 o.out_dir.c_str());
    return common::kExitUsage;
  }
  if (o.resume()) o.out_dir = o.resume_dir;
  if (shard_text.empty()) {
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
    const char* min = std::getenv("SLURM_ARRAY_TASK_MIN");
    if (id != nullptr && count != nullptr) {
      const std::uint64_t first = min != nullptr ? std::strtoull(min, nullptr, 10) : 0;
      shard_text = std::to_string(std::strtoull(id, nullptr, 10) - first + 1) + "/" + count;
    }
  }
  if (!shard_text.empty() && !parse_shard(shard_text, o.shard_k, o.shard_n)) {
    std::fprintf(stderr, "juggler campaign: --shard: expected K/N with 1 <= K <= N, got %s\n",
                 shard_text.c_str());
    return common::kExitUsage;
  }
  return std::nullopt;
}

// The campaign file, its base config and the episodes of this shard, every episode's config
// checked before anything runs (a bad draw fails here, once). Throws cfg::ConfigError.
void load_shard(const CampaignOptions& o, const cfg::DeploymentRegistry& deployments,
                CampaignSpec& spec, cfg::Config& base, std::vector<Episode>& shard) {
  spec = load_campaign(o.file);
  if (o.episodes) spec.episodes = *o.episodes;
  if (o.duration_s) spec.duration_s = *o.duration_s;
  cfg::LoadOptions load;
  load.data_dir = o.data_dir;
  base = load_with_campaign_sets(spec, deployments, load);
  const double centre_x = spec.has_start_center ? spec.start_center_x_m : base.law.center.x();
  const double centre_y = spec.has_start_center ? spec.start_center_y_m : base.law.center.y();
  for (std::uint64_t i = 0; i < spec.episodes; ++i) {
    Episode e = draw_episode(spec, i, centre_x, centre_y);
    if (i % o.shard_n == o.shard_k - 1) {
      // The overrides the episode's own command line gives (episode_argv), in its order.
      std::vector<std::string> sets = episode_overrides(e, spec.sets);
      sets.push_back("seed=" + std::to_string(e.seed));
      (void)cfg::load_config(spec.config_file, sets, deployments, load);
      shard.push_back(std::move(e));
    }
  }
}

// What makes the episodes' commands and results: a resume must match it line for line.
std::string campaign_key(const CampaignOptions& o, const CampaignSpec& spec,
                         const std::string& exe) {
  char duration[32];
  std::snprintf(duration, sizeof duration, "%.17g", spec.duration_s);
  return "kind=campaign\nbinary=" + exe + "\ncampaign=" + o.file +
         "\ncampaign_digest=" + digest(common::read_text(o.file)) + "\nconfig=" + spec.config_file +
         "\nconfig_digest=" + config_digest(spec.config_file) + "\nname=" + spec.name +
         "\nepisodes=" + std::to_string(spec.episodes) + "\nseed=" + std::to_string(spec.seed) +
         "\nduration_s=" + duration + "\nshard=" + std::to_string(o.shard_k) + "/" +
         std::to_string(o.shard_n) + "\ndata_dir=" + o.data_dir + "\n";
}

// The episodes as child processes of this binary, each writing its summary and log as
// EPISODE_DIR/NNNNNN.json and .log; `commands` the replay command of each.
std::vector<EpisodeJob> campaign_jobs(const CampaignOptions& o, const CampaignSpec& spec,
                                      const std::string& exe, const std::string& episode_dir,
                                      const std::vector<Episode>& shard,
                                      std::vector<std::string>& commands) {
  std::vector<EpisodeJob> jobs_list;
  for (const Episode& e : shard) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "/%06llu", static_cast<unsigned long long>(e.index));
    const std::string base = episode_dir + buf;
    EpisodeJob job;
    job.argv = episode_argv(exe, spec.config_file, spec.duration_s, e, spec.sets, o.data_dir);
    commands.push_back(shell_line(job.argv));
    job.argv.insert(job.argv.end(), {"--summary", base + ".json", "--quiet"});
    job.log_file = base + ".log";
    job.key = std::string(buf + 1) + " " + commands.back();
    job.result_file = base + ".json";
    jobs_list.push_back(std::move(job));
  }
  return jobs_list;
}

// The progress of a campaign on stderr: a bar on a terminal, else a line every tenth.
class CampaignProgress {
 public:
  CampaignProgress(const std::string& name, std::size_t total, bool quiet)
      : name_(name),
        total_(total),
        quiet_(quiet),
        tty_(!quiet && isatty(STDERR_FILENO) != 0),
        line_every_(std::max<std::size_t>(1, total / 10)) {}
  ~CampaignProgress() {
    if (tty_) std::fputc('\n', stderr);
  }
  CampaignProgress(const CampaignProgress&) = delete;
  CampaignProgress& operator=(const CampaignProgress&) = delete;

  void done(std::size_t done, int status) {
    if (status == 0) ++ok_;
    if (tty_) {
      const int width = 30;
      const auto filled =
          static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total_));
      std::fprintf(stderr, "\r  campaign %s [%s%s] %zu/%zu episodes, %zu juggling", name_.c_str(),
                   std::string(static_cast<std::size_t>(filled), '#').c_str(),
                   std::string(static_cast<std::size_t>(width - filled), '.').c_str(), done, total_,
                   ok_);
    } else if (!quiet_ && (done % line_every_ == 0 || done == total_)) {
      std::fprintf(stderr, "  campaign %s: %zu/%zu episodes, %zu juggling\n", name_.c_str(), done,
                   total_, ok_);
    }
  }
  [[nodiscard]] std::size_t ok() const { return ok_; }

 private:
  const std::string name_;
  const std::size_t total_;
  const bool quiet_, tty_;
  const std::size_t line_every_;
  std::size_t ok_ = 0;
};

}  // namespace

int campaign_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  if (argc > 1 && std::string(argv[1]) == "merge") return merge_main(argc - 1, argv + 1);
  CampaignOptions o;
  if (const auto status = parse_campaign_options(argc, argv, o)) return *status;
  CampaignSpec spec;
  cfg::Config base;
  std::vector<Episode> shard;
  if (const auto status =
          common::load_or_usage_error([&] { load_shard(o, deployments, spec, base, shard); })) {
    return *status;
  }
  std::string out_dir = o.out_dir.empty() ? "out/campaign-" + spec.name : o.out_dir;
  const std::string resume_line = resume_command(argc, argv, out_dir);
  if (o.shard_n > 1) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "/shard-%03llu-of-%03llu",
                  static_cast<unsigned long long>(o.shard_k),
                  static_cast<unsigned long long>(o.shard_n));
    out_dir += buf;
  }
  const std::string episode_dir = out_dir + "/episodes";
  const std::string exe = self_exe();
  const std::string key = campaign_key(o, spec, exe);
  if (o.resume()) {
    if (const auto status = common::load_or_usage_error(
            [&] { check_resume_key("juggler campaign", out_dir, key); })) {
      return *status;
    }
  }
  fs::create_directories(episode_dir);
  if (!o.resume()) write_resume_key(out_dir, key);
  EpisodeJournal journal(out_dir + "/finished.txt", o.resume());
  std::vector<std::string> commands;
  const std::vector<EpisodeJob> jobs_list =
      campaign_jobs(o, spec, exe, episode_dir, shard, commands);
  if (o.resume() && !o.quiet) {
    std::size_t kept = 0;
    for (const EpisodeJob& job : jobs_list)
      kept += journal.status_of(job.key) && fs::exists(job.result_file) ? 1 : 0;
    std::fprintf(stderr,
                 "juggler campaign: resuming %s: %zu of %zu episodes kept, running the other %zu\n",
                 out_dir.c_str(), kept, shard.size(), shard.size() - kept);
  }

  std::vector<int> status;
  std::size_t ok = 0;
  {
    CampaignProgress progress(spec.name, shard.size(), o.quiet);
    const InterruptGuard interrupts("juggler campaign");
    status = run_jobs(
        jobs_list, o.jobs, [&](std::size_t done, std::size_t, int st) { progress.done(done, st); },
        &journal);
    ok = progress.ok();
  }

  std::vector<EpisodeResult> rows;
  for (std::size_t i = 0; i < shard.size(); ++i) {
    if (status[i] == kJobNotRun) continue;
    EpisodeResult r =
        read_episode_result(shard[i], status[i], jobs_list[i].result_file, base.law.apex_height_m);
    r.command = commands[i];
    rows.push_back(std::move(r));
  }
  const core::PaddleReach reach = core::paddle_reach(base.robot);
  Meta meta{spec.name, spec.episodes, base.law.apex_height_m, {reach.centre_m(), reach.rim_m()}};
  common::write_text(out_dir + "/campaign.meta", meta_text(meta));
  write_tables(out_dir, meta, rows);
  if (rows.size() < shard.size()) {
    // What finished is kept (the tables above, of those episodes only, say so on their first line).
    common::write_text(out_dir + "/summary.md",
                       "**Interrupted: " + std::to_string(rows.size()) + " of " +
                           std::to_string(shard.size()) + " episodes finished.** Resume: `" +
                           resume_line + "`\n\n" + common::read_text(out_dir + "/summary.md"));
    std::fprintf(stderr,
                 "juggler campaign: interrupted: %zu of %zu episodes finished, kept in "
                 "%s/episodes.csv; resume with: %s\n",
                 rows.size(), shard.size(), out_dir.c_str(), resume_line.c_str());
    return common::kExitInterrupted;
  }
  std::size_t unreachable = 0;
  for (const EpisodeResult& r : rows) unreachable += r.end_reason == "unreachable" ? 1 : 0;
  std::printf(
      "campaign %s: %zu of %zu episodes juggling to the end (%zu refused as unreachable); wrote "
      "%s/episodes.csv and summary.md\n",
      spec.name.c_str(), ok, rows.size(), unreachable, out_dir.c_str());
  return common::kExitOk;
}

}  // namespace juggler::episodes
