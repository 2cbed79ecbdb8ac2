#include "juggler/episodes/pool.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>

#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/common/exit_codes.hpp"
#include "juggler/common/files.hpp"

namespace juggler::episodes {
namespace {

namespace fs = std::filesystem;

}  // namespace

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("campaign: cannot find the juggler binary (/proc/self/exe)");
  return p.string();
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
    std::istringstream in(common::read_text(file));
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

}  // namespace juggler::episodes
