#pragma once
// Real-time settings for the loop thread (config `realtime:`): SCHED_FIFO, CPU pinning,
// mlockall and a pre-faulted stack. Start-up and shutdown only.
#include <string>
#include <vector>

#include "juggler/cfg/config.hpp"

namespace juggler::platform {

/// Applies `settings` to the calling thread (the loop thread) for its lifetime, and restores the
/// previous scheduling policy, CPU affinity and memory locking when destroyed. Threads created
/// while it is alive inherit the policy and affinity, so start ordinary threads (the telemetry
/// drain) before. Mode off: does nothing. Mode try: a setting that fails is skipped and described
/// in `warnings()`. Mode enforce: throws std::runtime_error (one line) on the first failure, after
/// undoing what it applied.
/// Puts every other thread of this process (the telemetry drain, Cyclone DDS's receive, timed
/// event and garbage-collector threads) on SCHED_FIFO at `priority`, which must be below the
/// loop's, children reset to ordinary on fork. Why: the loop takes locks those threads hold for
/// microseconds (a DDS read against Cyclone's receive thread), and ordinary load on the other
/// core must not starve them while they hold one (priority inversion), nor at shutdown, when the
/// loop waits for them. Returns one line per thread that could not be changed.
[[nodiscard]] std::vector<std::string> make_other_threads_realtime(int priority);

/// What the real-time set-up applied to the loop thread (the summary's `realtime_*`).
struct RealtimeApplied {
  const char* policy = "SCHED_OTHER";  ///< the thread's scheduling policy while the loop ran
  int priority = 0;                    ///< its SCHED_FIFO priority (0: not FIFO)
  int cpu = -1;                        ///< the CPU it was pinned to (-1: not pinned)
  bool memory_locked = false;          ///< mlockall succeeded (and the stack was pre-faulted)
};

/// The one-line refusals, each saying how to grant what is missing (docs/deployment.md,
/// "Real-time set-up"). `error` is the call's errno. Exposed for tests.
[[nodiscard]] std::string fifo_refusal(int priority, int error);
[[nodiscard]] std::string memlock_refusal(int error);
[[nodiscard]] std::string pin_refusal(int cpu, int error);

class RealtimeScope {
 public:
  explicit RealtimeScope(const cfg::RealtimeSettings& settings);
  ~RealtimeScope();
  RealtimeScope(const RealtimeScope&) = delete;
  RealtimeScope& operator=(const RealtimeScope&) = delete;

  [[nodiscard]] const std::vector<std::string>& warnings() const noexcept { return warnings_; }
  /// True when the thread runs SCHED_FIFO now.
  [[nodiscard]] bool fifo() const noexcept { return fifo_; }
  /// What is applied now.
  [[nodiscard]] RealtimeApplied applied() const noexcept;

 private:
  void failed(const cfg::RealtimeSettings& settings, const std::string& what);
  void restore() noexcept;

  std::vector<std::string> warnings_;
  bool fifo_ = false, pinned_ = false, locked_ = false;
  int priority_ = 0, cpu_ = -1;
  int old_policy_ = 0;
  int old_priority_ = 0;
  std::vector<unsigned char> old_affinity_;  // a cpu_set_t's bytes
};

/// The real-time set-up both programs' loops share: the calling thread's RealtimeScope, its
/// warnings printed as `PROGRAM: realtime: ...` lines, and (once every helper thread exists) those
/// threads put on SCHED_FIFO below the loop. Throws as RealtimeScope does.
class LoopRealtime {
 public:
  LoopRealtime(const cfg::RealtimeSettings& settings, const char* program);
  /// The loop is SCHED_FIFO: every other thread of the process to FIFO at the loop's priority
  /// minus 40 (make_other_threads_realtime), a line per thread that could not be changed.
  void promote_helper_threads() const;
  [[nodiscard]] bool fifo() const noexcept { return scope_.fifo(); }
  [[nodiscard]] RealtimeApplied applied() const noexcept { return scope_.applied(); }

 private:
  RealtimeScope scope_;
  const char* program_;
  int helper_priority_;
};

}  // namespace juggler::platform
