#pragma once
// The process pool that runs episodes as child processes of `juggler` itself, the journal of the
// finished ones, and the Ctrl-C / SIGTERM guard of a campaign or a tune.
// Not real-time code: everything here allocates and throws.
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace juggler::episodes {

/// The `juggler` binary running this process (/proc/self/exe). Throws std::runtime_error.
[[nodiscard]] std::string self_exe();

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

}  // namespace juggler::episodes
