#include "juggler/hil/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace juggler::hil {

void read_realtime_section(cfg::Map& m, RealtimeSettings& r) {
  using Mode = RealtimeSettings::Mode;
  m.choice("mode", r.mode, {{"ignore", Mode::kIgnore}, {"try", Mode::kTry}, {"enforce", Mode::kEnforce}},
           cfg::Presence::kOptional);
  m.optional("priority", r.priority, cfg::closed(1, 99));
  m.optional("cpu", r.cpu, cfg::closed(-1, 1023));
}

std::string apply_realtime(const RealtimeSettings& rt) noexcept {
  if (rt.mode == RealtimeSettings::Mode::kIgnore) return {};
  std::string problem;
  auto note = [&problem](const char* what, int err) {
    if (!problem.empty()) problem += "; ";
    problem += what;
    problem += ": ";
    problem += std::strerror(err);
  };
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) note("mlockall", errno);
  sched_param sp{};
  sp.sched_priority = rt.priority;
  if (const int e = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp); e != 0) note("SCHED_FIFO", e);
  if (rt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(rt.cpu), &set);
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0) note("CPU pinning", e);
  }
  return problem;
}

}  // namespace juggler::hil
