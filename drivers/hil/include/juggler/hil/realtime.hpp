#pragma once
// Real-time scheduling of a loop thread (after libfranka's realtime setting): SCHED_FIFO at a
// priority, mlockall, optionally pinned to one CPU. `ignore` lets CI and laptops run without
// privileges; `try` uses what the system permits; `enforce` refuses to run without it.
#include <cstdint>
#include <string>

#include "juggler/cfg/tree.hpp"

namespace juggler::hil {

struct RealtimeSettings {
  enum class Mode : std::uint8_t { kIgnore, kTry, kEnforce };
  Mode mode = Mode::kIgnore;
  int priority = 80;  ///< SCHED_FIFO priority (1..99)
  int cpu = -1;       ///< pin to this CPU; -1: no pinning
};

/// Reads `mode` (ignore | try | enforce), `priority`, `cpu` of a `realtime:` map.
void read_realtime_section(cfg::Map& m, RealtimeSettings& out);

/// Applies `settings` to the calling thread and the process's memory. Returns "" on success (or
/// with mode ignore), else what failed, one line. Not for the loop's steady state: a system call
/// each; call once, on the loop thread, before its first real-time period.
[[nodiscard]] std::string apply_realtime(const RealtimeSettings& settings) noexcept;

}  // namespace juggler::hil
