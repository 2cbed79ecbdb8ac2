#include "juggler/platform/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace juggler::platform {
namespace {

constexpr std::size_t kPrefaultStackBytes = 512 * 1024;

// Touches the stack below the caller so the loop never page-faults on it (kept by mlockall).
[[gnu::noinline]] void prefault_stack() {
  unsigned char stack[kPrefaultStackBytes];
  std::memset(stack, 0, sizeof stack);
  asm volatile("" : : "r"(stack) : "memory");  // keep the writes
}

// The process's effective capabilities include `bit` (linux/capability.h numbering), from
// /proc/self/status; false when it cannot tell.
bool has_capability(int bit) {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return false;
  char line[256];
  unsigned long long eff = 0;
  bool found = false;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::sscanf(line, "CapEff: %llx", &eff) == 1) {
      found = true;
      break;
    }
  }
  std::fclose(f);
  return found && ((eff >> bit) & 1ULL) != 0;
}

constexpr int kCapIpcLock = 14;
constexpr int kCapSysNice = 23;

std::string limit_text(rlim_t value, double scale, const char* unit) {
  if (value == RLIM_INFINITY) return "unlimited";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f%s", static_cast<double>(value) / scale, unit);
  return buf;
}

// The CPUs this process may run on, as a list ("0-1", "0,2-3").
std::string allowed_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) != 0) return "unknown";
  std::string out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (!CPU_ISSET(c, &set)) continue;
    int last = c;
    while (last + 1 < CPU_SETSIZE && CPU_ISSET(last + 1, &set)) ++last;
    char range[32];
    if (last > c) {
      std::snprintf(range, sizeof range, "%s%d-%d", out.empty() ? "" : ",", c, last);
    } else {
      std::snprintf(range, sizeof range, "%s%d", out.empty() ? "" : ",", c);
    }
    out.append(range);
    c = last;
  }
  return out;
}

}  // namespace

std::string fifo_refusal(int priority, int error) {
  rlimit rt{};
  (void)::getrlimit(RLIMIT_RTPRIO, &rt);
  const bool nice = has_capability(kCapSysNice);
  std::string line = "cannot set SCHED_FIFO priority " + std::to_string(priority) + ": " +
                     std::strerror(error) + " (CAP_SYS_NICE " + (nice ? "held" : "not held") +
                     ", RLIMIT_RTPRIO " + limit_text(rt.rlim_cur, 1.0, "") + ")";
  if (nice || (rt.rlim_cur != RLIM_INFINITY && rt.rlim_cur >= static_cast<rlim_t>(priority))) {
    // Granted, yet refused: a cgroup without real-time runtime (cgroup v1's cpu.rt_runtime_us).
    return line +
           "; both would allow it: give the process's cgroup real-time runtime "
           "(cpu.rt_runtime_us), or set realtime.mode: off";
  }
  return line + "; grant one: RLIMIT_RTPRIO >= " + std::to_string(priority) + " (ulimit -r " +
         std::to_string(priority) + ", LimitRTPRIO=" + std::to_string(priority) +
         " in the systemd unit, or rtprio in /etc/security/limits.conf) or CAP_SYS_NICE "
         "(run as root, or setcap cap_sys_nice+ep on the binary); or set realtime.mode: off";
}

std::string memlock_refusal(int error) {
  rlimit ml{};
  (void)::getrlimit(RLIMIT_MEMLOCK, &ml);
  return std::string("cannot lock memory (mlockall): ") + std::strerror(error) + " (CAP_IPC_LOCK " +
         (has_capability(kCapIpcLock) ? "held" : "not held") + ", RLIMIT_MEMLOCK " +
         limit_text(ml.rlim_cur, 1024.0, " KiB") +
         "); grant one: RLIMIT_MEMLOCK unlimited (ulimit -l unlimited, LimitMEMLOCK=infinity in "
         "the systemd unit, or memlock in /etc/security/limits.conf) or CAP_IPC_LOCK (run as "
         "root, or setcap cap_ipc_lock+ep on the binary); or set realtime.lock_memory: false";
}

std::string pin_refusal(int cpu, int error) {
  std::string online = "unknown";
  if (std::FILE* f = std::fopen("/sys/devices/system/cpu/online", "r")) {
    char buf[128] = "";
    if (std::fgets(buf, sizeof buf, f) != nullptr) {
      online = buf;
      while (!online.empty() && (online.back() == '\n' || online.back() == ' ')) online.pop_back();
    }
    std::fclose(f);
  }
  return "cannot pin the loop thread to CPU " + std::to_string(cpu) + ": " + std::strerror(error) +
         " (CPUs on-line " + online + ", this process's affinity " + allowed_cpus() +
         "); set realtime.cpu to an on-line CPU this process's cpuset allows, or allow CPU " +
         std::to_string(cpu) +
         " (taskset -c, CPUAffinity= in the systemd unit, the cgroup's "
         "cpuset.cpus)";
}

RealtimeScope::RealtimeScope(const cfg::RealtimeSettings& s) {
  using Mode = cfg::RealtimeSettings::Mode;
  if (s.mode == Mode::kOff) return;

  if (s.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      locked_ = true;
      prefault_stack();
    } else {
      failed(s, memlock_refusal(errno));
    }
  }
  if (s.cpu >= 0) {
    cpu_set_t old_set;
    CPU_ZERO(&old_set);
    (void)::pthread_getaffinity_np(::pthread_self(), sizeof old_set, &old_set);
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<std::size_t>(s.cpu), &set);
    const int rc = ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
    if (rc == 0) {
      pinned_ = true;
      cpu_ = s.cpu;
      const auto* bytes = reinterpret_cast<const unsigned char*>(&old_set);
      old_affinity_.assign(bytes, bytes + sizeof old_set);
    } else {
      failed(s, pin_refusal(s.cpu, rc));
    }
  }
  sched_param old_param{};
  (void)::pthread_getschedparam(::pthread_self(), &old_policy_, &old_param);
  old_priority_ = old_param.sched_priority;
  sched_param param{};
  param.sched_priority = s.priority;
  // Reset on fork: a child (gnuplot for the plot) starts as an ordinary process, not at our
  // priority. sched_setscheduler(0, ...) sets the calling thread's policy on Linux.
  const int rc = ::sched_setscheduler(0, SCHED_FIFO | SCHED_RESET_ON_FORK, &param) == 0 ? 0 : errno;
  if (rc == 0) {
    fifo_ = true;
    priority_ = s.priority;
  } else {
    failed(s, fifo_refusal(s.priority, rc));
  }
}

RealtimeApplied RealtimeScope::applied() const noexcept {
  RealtimeApplied a;
  if (fifo_) {
    a.policy = "SCHED_FIFO";
    a.priority = priority_;
  }
  a.cpu = pinned_ ? cpu_ : -1;
  a.memory_locked = locked_;
  return a;
}

RealtimeScope::~RealtimeScope() { restore(); }

std::vector<std::string> make_other_threads_realtime(int priority) {
  std::vector<std::string> problems;
  const auto self = static_cast<long>(::syscall(SYS_gettid));
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const std::string name = entry.path().filename().string();
    const long tid = std::strtol(name.c_str(), nullptr, 10);
    if (tid <= 0 || tid == self) continue;
    sched_param param{};
    param.sched_priority = priority;
    if (::sched_setscheduler(static_cast<pid_t>(tid), SCHED_FIFO | SCHED_RESET_ON_FORK, &param) !=
        0) {
      problems.push_back("thread " + name + ": cannot set SCHED_FIFO priority " +
                         std::to_string(priority) + ": " + std::strerror(errno));
    }
  }
  if (ec) problems.push_back("cannot list /proc/self/task: " + ec.message());
  return problems;
}

void RealtimeScope::failed(const cfg::RealtimeSettings& s, const std::string& what) {
  if (s.mode == cfg::RealtimeSettings::Mode::kEnforce) {
    restore();
    throw std::runtime_error(what);
  }
  warnings_.push_back(what);
}

void RealtimeScope::restore() noexcept {
  if (fifo_) {
    sched_param param{};
    param.sched_priority = old_priority_;
    (void)::pthread_setschedparam(::pthread_self(), old_policy_, &param);
    fifo_ = false;
  }
  if (pinned_) {
    cpu_set_t set;
    std::memcpy(&set, old_affinity_.data(), sizeof set);
    (void)::pthread_setaffinity_np(::pthread_self(), sizeof set, &set);
    pinned_ = false;
  }
  if (locked_) {
    (void)::munlockall();
    locked_ = false;
  }
}

LoopRealtime::LoopRealtime(const cfg::RealtimeSettings& settings, const char* program)
    : scope_(settings), program_(program), helper_priority_(std::max(1, settings.priority - 40)) {
  for (const std::string& warning : scope_.warnings()) {
    std::fprintf(stderr, "%s: realtime: %s\n", program_, warning.c_str());
  }
}

void LoopRealtime::promote_helper_threads() const {
  if (!scope_.fifo()) return;
  for (const std::string& line : make_other_threads_realtime(helper_priority_)) {
    std::fprintf(stderr, "%s: realtime: %s\n", program_, line.c_str());
  }
}

}  // namespace juggler::platform
