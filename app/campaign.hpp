#pragma once
// `juggler campaign`: many simulated episodes with parameters drawn from a seeded distribution
// (a campaign file, cfg/campaigns/*.yaml), run in parallel child processes of `juggler` itself,
// split into shards and merged into one deterministic table (README "Campaigns").
// Not real-time code: everything here allocates and throws.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"

namespace juggler::app {

/// A closed interval a parameter is drawn from, uniformly; lo == hi is a fixed value.
struct DrawRange {
  bool set = false;  ///< false: the parameter keeps the base config's value
  double lo = 0.0;
  double hi = 0.0;
};

/// A real ball: the campaign draws one of a list.
struct BallKind {
  std::string name;
  double mass_kg = 0.0;
  double radius_m = 0.0;
};

/// A campaign file, read strictly (unknown keys, wrong types and ranges fail with FILE:LINE).
struct CampaignSpec {
  std::string file;         ///< the campaign file as given
  std::string name;         ///< `name`
  std::string config_file;  ///< `config`, resolved against the campaign file's directory
  std::uint64_t episodes = 0;
  std::uint64_t seed = 0;
  double duration_s = 60.0;
  /// `set`: config overrides (`KEY=VALUE`, as `--set`) applied to every episode. None names a
  /// key the draws write (nor a section holding one, nor one inside one, nor `seed`):
  /// load_campaign refuses it, so a drawn value is never overridden, whatever the order.
  std::vector<std::string> sets;
  /// Where each of `sets` was written in the campaign file (an error in one names its line).
  std::vector<cfg::Origin> set_origins;
  /// `draw.start_center_m`: the xy point the start radius is drawn around (default: the law's
  /// axis).
  bool has_start_center = false;
  double start_center_x_m = 0.0;
  double start_center_y_m = 0.0;
  DrawRange
      start_radius_m;  ///< horizontal distance from the start centre (uniform over the annulus)
  DrawRange start_height_m;      ///< start height (base frame z)
  DrawRange start_speed_xy_mps;  ///< horizontal start speed, in a uniformly drawn direction
  DrawRange start_velocity_z_mps;
  std::vector<BallKind> balls;  ///< empty: the config's ball
  DrawRange restitution;
  DrawRange drag_coefficient;
  DrawRange camera_rate_hz;
  DrawRange camera_latency_s;
  DrawRange camera_noise_m;
  DrawRange camera_dropout_probability;
  std::vector<std::string> robots;  ///< empty: the config's robot
};

/// Reads a campaign file. Throws cfg::ConfigError (`FILE:LINE: KEY: expected ..., got ...`),
/// also for a `set:` entry that names a drawn key (`FILE:LINE: set[I]: expected a key the
/// episodes do not draw, got KEY=VALUE (draw: sets KEY per episode; drop one of the two)`).
[[nodiscard]] CampaignSpec load_campaign(const std::string& file);

/// One episode: its index, its seed, and the `--set` overrides that make it; replayable alone
/// with `juggler --config CONFIG --duration D --seed SEED --set ...`.
struct Episode {
  std::uint64_t index = 0;
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, std::string>> sets;  ///< key, value text (in column order)
};

/// Draws episode `index` of `spec` (deterministic: a function of the campaign seed and the index
/// only). `axis_x/y` the law's axis of the base config.
[[nodiscard]] Episode draw_episode(const CampaignSpec& spec, std::uint64_t index, double axis_x,
                                   double axis_y);

/// One finished episode, as its table row holds it.
struct EpisodeResult {
  Episode episode;
  int exit_status = 0;
  bool success = false;    ///< exit 0 and still juggling at the end
  std::string end_reason;  ///< none, dropped, carried, stalled, fault, error
  double sim_time_s = 0.0;
  double time_to_end_s = 0.0;  ///< the episode's duration when it did not end
  std::uint64_t hits = 0;
  double lateral_rms_m = 0.0;
  double apex_mean_m = 0.0;
  double apex_error_m = 0.0;  ///< |apex mean - law.apex_height_m|
  double apex_std_m = 0.0;    ///< spread of the apexes (not in the table; `juggler tune` uses it)
  /// The estimator's online restitution at the end, relative to the paddle: the ball's and the
  /// arm's give together (NaN when fewer than 3 bounces were measured). docs/results.md relates
  /// it to what the arm's acceleration limits can sustain.
  double restitution_estimate = 0.0;
  std::string command;  ///< the replay command line
};

/// The Wilson score interval for k successes in n trials at z (1.96: 95 %).
void wilson_interval(std::uint64_t k, std::uint64_t n, double z, double& lo, double& hi);

/// The CSV table of `rows` (sorted by episode), deterministic: no wall time.
[[nodiscard]] std::string episodes_csv(const std::vector<EpisodeResult>& rows);
/// Parses a table written by episodes_csv. Throws std::runtime_error naming FILE:LINE.
[[nodiscard]] std::vector<EpisodeResult> parse_episodes_csv(const std::string& text,
                                                            const std::string& file);
/// The Markdown summary of a complete campaign.
[[nodiscard]] std::string campaign_summary_md(const std::string& name, double target_apex_m,
                                              const std::vector<EpisodeResult>& rows);

/// The `juggler` binary running this process (/proc/self/exe). Throws std::runtime_error.
[[nodiscard]] std::string self_exe();
/// Whole-file read and write; throw std::runtime_error naming the file.
[[nodiscard]] std::string read_text(const std::string& file);
void write_text(const std::string& file, const std::string& text);

/// The config overrides episode `e` runs with, in the order `juggler` applies them: its draws
/// (`KEY=VALUE`), then `extra_sets`. What `juggler campaign` validates before running anything,
/// and the `--set`s of episode_argv.
[[nodiscard]] std::vector<std::string> episode_overrides(
    const Episode& e, const std::vector<std::string>& extra_sets);

/// The command line that runs episode `e` alone: `exe --config CONFIG --duration D --seed SEED`,
/// then episode_overrides(e, extra_sets) as `--set`s.
[[nodiscard]] std::vector<std::string> episode_argv(const std::string& exe,
                                                    const std::string& config_file,
                                                    double duration_s, const Episode& e,
                                                    const std::vector<std::string>& extra_sets,
                                                    const std::string& data_dir);

/// `argv` as one shell command line, each word quoted where the shell would split or expand it.
[[nodiscard]] std::string shell_line(const std::vector<std::string>& argv);

/// One child process: its argv (argv[0] the binary), the file its stdout and stderr go to, the
/// key it is kept under in an EpisodeJournal (empty: not kept) and the file it writes its result
/// to (a journaled job whose result file is gone runs again).
struct EpisodeJob {
  std::vector<std::string> argv;
  std::string log_file;
  std::string key;
  std::string result_file;
};

/// Ctrl-C (SIGINT) and SIGTERM while a campaign or a tune runs its episodes. While one lives, the
/// first signal makes run_jobs launch no more episodes and wait for the running ones to finish
/// (one line on stderr says so); the second stops them (SIGTERM: each ends at its next cycle and
/// counts as not run), a third kills them. The destructor restores the previous handlers.
/// `program` prefixes its lines (`juggler campaign`). One at a time per process.
class InterruptGuard {
 public:
  explicit InterruptGuard(std::string program);
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  /// Signals received since the guard was made (0 without one).
  [[nodiscard]] static int count();
};

/// The episodes of an output directory that ended on their own, one line `STATUS KEY` each,
/// appended and flushed to disk as each ends: what an interrupted (or killed) campaign or tune
/// keeps, and what `--resume` does not run again. A torn last line is ignored.
class EpisodeJournal {
 public:
  /// Opens `file`; `resume` keeps the lines already there, else the file starts empty.
  /// Throws std::runtime_error naming the file.
  EpisodeJournal(const std::string& file, bool resume);
  ~EpisodeJournal();
  EpisodeJournal(const EpisodeJournal&) = delete;
  EpisodeJournal& operator=(const EpisodeJournal&) = delete;
  /// The exit status `key` ended with, if it did.
  [[nodiscard]] std::optional<int> status_of(const std::string& key) const;
  /// Keeps `key`'s status (appends a line and flushes it to disk).
  void record(const std::string& key, int status);
  [[nodiscard]] std::size_t size() const { return done_.size(); }

 private:
  std::map<std::string, int> done_;
  std::FILE* out_ = nullptr;
};

/// The status run_jobs gives a job it did not run to its end (interrupted before or during it).
inline constexpr int kJobNotRun = -1;

/// Runs `jobs_list` as child processes, at most `jobs` at once (one per core: the episodes are
/// single-threaded), and returns their exit statuses in list order (128 + signal if killed).
/// A job `journal` already holds is not run again: its status is the journal's. Each child has
/// its own process group, so a terminal's Ctrl-C reaches only this process, and InterruptGuard
/// decides; a job interrupted (exit 130, or stopped by the guard) or never started is kJobNotRun
/// and is not journaled. `on_done(done, index, status)` runs in this process after each child
/// ends, and first for each job the journal holds.
[[nodiscard]] std::vector<int> run_jobs(
    const std::vector<EpisodeJob>& jobs_list, unsigned jobs,
    const std::function<void(std::size_t done, std::size_t index, int status)>& on_done,
    EpisodeJournal* journal = nullptr);

/// `--resume DIR` of a campaign or a tune: `DIR/resume.key`, lines `NAME=VALUE` naming what makes
/// the run (the binary, the files and their contents, seeds, counts, options). A fresh run writes
/// it; a resume compares it with its own and throws cfg::ConfigError `PROGRAM: --resume DIR: ...`
/// naming the first line that differs (or a directory without one).
void write_resume_key(const std::string& dir, const std::string& key);
void check_resume_key(const std::string& program, const std::string& dir, const std::string& key);
/// A stable 64-bit digest (FNV-1a, hex) of `text`: the resume key's stand-in for a file's contents.
[[nodiscard]] std::string digest(const std::string& text);
/// digest() of a config as loaded with its `base:` chain (an edit to any file of it changes it).
[[nodiscard]] std::string config_digest(const std::string& config_file);
/// The command line to resume this one: `juggler SUBCOMMAND ARGS`, `--out X` (and any
/// `--resume`) replaced by `--resume out_dir`.
[[nodiscard]] std::string resume_command(int argc, char** argv, const std::string& out_dir);

/// An episode's result from the summary JSON it wrote (`juggler --summary`, read with
/// summary_from_json); a missing or unreadable summary reads as end_reason `error`. `target_apex_m`
/// the law's apex target (for the apex error).
[[nodiscard]] EpisodeResult read_episode_result(const Episode& e, int exit_status,
                                                const std::string& summary_file,
                                                double target_apex_m);

/// `juggler campaign ...` (argv[0] is "campaign"). Returns the exit status.
int campaign_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments);

}  // namespace juggler::app
