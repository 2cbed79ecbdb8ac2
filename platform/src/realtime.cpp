#include "juggler/platform/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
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

}  // namespace

RealtimeScope::RealtimeScope(const cfg::RealtimeSettings& s) {
  using Mode = cfg::RealtimeSettings::Mode;
  if (s.mode == Mode::kOff) return;

  if (s.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      locked_ = true;
      prefault_stack();
    } else {
      failed(s, std::string("cannot lock memory (mlockall): ") + std::strerror(errno) +
                    " (needs CAP_IPC_LOCK or a large enough memlock limit)");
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
      const auto* bytes = reinterpret_cast<const unsigned char*>(&old_set);
      old_affinity_.assign(bytes, bytes + sizeof old_set);
    } else {
      failed(s, "cannot pin the loop thread to CPU " + std::to_string(s.cpu) + ": " +
                    std::strerror(rc));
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
  } else {
    failed(s, "cannot set SCHED_FIFO priority " + std::to_string(s.priority) + ": " +
                  std::strerror(rc) + " (needs CAP_SYS_NICE or an rtprio limit)");
  }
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
