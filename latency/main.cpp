// juggler-latency: how late the juggler's loop wakes for the arm's state, on this machine, with
// the real-time set-up and the FRI client the hil and lab deployments run (wakeup.hpp), printed
// as cyclictest prints its histogram so that the two compare line for line
// (bench/latency_vs_cyclictest.sh; README "juggler-latency").
#include <sched.h>

#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "juggler/common/cli.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/hal/fields.hpp"
#include "wakeup.hpp"

namespace {

namespace latency = juggler::latency;
using juggler::cfg::RealtimeSettings;

constexpr const char* kProgram = "juggler-latency";
/// The fixed storage the loop fills is sized before it starts: bounded.
constexpr double kMaxSamples = 10'000'000;

struct Options {
  int period_us = 1000;
  int priority = 90;
  double seconds = 10.0;
  std::optional<int> cpu;  // unpinned when not given
  std::optional<int> sender_cpu;
  std::string json_file;
  std::string histfile;
  std::optional<int> histogram_us;  // default: one period
  std::string realtime = "try";
  std::string path = "fri";
};

bool cpu_allowed(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return false;
  return cpu >= 0 && cpu < CPU_SETSIZE && CPU_ISSET(static_cast<std::size_t>(cpu), &set);
}

/// The sender's CPU when none is given: another one than the loop's (the lowest allowed), if the
/// loop is pinned; else unpinned (-1).
int other_cpu(int loop_cpu) {
  if (loop_cpu < 0) return -1;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (c != loop_cpu && cpu_allowed(c)) return c;
  }
  return loop_cpu;  // one CPU: shared (a warning says so)
}

void check(const Options& o) {
  if (o.period_us % 1000 != 0) {
    throw CLI::ValidationError("--period-us", std::to_string(o.period_us) +
                                                  " is not a whole number of milliseconds (FRI "
                                                  "send periods are 1000-100000 us in ms steps)");
  }
  if (o.seconds * 1e6 / o.period_us > kMaxSamples) {
    throw CLI::ValidationError("--seconds", "more than 10000000 samples at this period");
  }
  for (const auto& [name, cpu] :
       {std::pair{"--cpu", o.cpu}, std::pair{"--sender-cpu", o.sender_cpu}}) {
    if (cpu && !cpu_allowed(*cpu)) {
      throw CLI::ValidationError(
          name, "CPU " + std::to_string(*cpu) + " is not one this process may run on");
    }
  }
}

RealtimeSettings::Mode mode_of(const std::string& name) {
  if (name == "off") return RealtimeSettings::Mode::kOff;
  if (name == "enforce") return RealtimeSettings::Mode::kEnforce;
  return RealtimeSettings::Mode::kTry;
}

std::string policy_of(bool fifo, int priority, int cpu) {
  std::string s = fifo ? "SCHED_FIFO " + std::to_string(priority) : std::string("SCHED_OTHER");
  return s + (cpu >= 0 ? " on CPU " + std::to_string(cpu) : std::string(" unpinned"));
}

nlohmann::ordered_json json_of(const latency::WakeupResult& r, const latency::LatencyFigures& f,
                               const Options& o, int sender_cpu) {
  nlohmann::ordered_json j;
  const auto put = [&j](std::string_view name, const auto& value) { j[std::string(name)] = value; };
  using juggler::hal::to_micros;
  juggler::hal::named_fields<
      "samples min_us median_us p99_us p999_us max_us overruns mean_us expected_samples "
      "above_period superseded never_delivered stale timeouts discarded_stamps path period_us "
      "priority cpu sender_cpu loop_fifo sender_fifo datagram_bytes sender_periods sender_skipped "
      "sender_late_median_us sender_late_p999_us sender_late_max_us">(
      put, f.samples, f.min_us, f.median_us, f.p99_us, f.p999_us, f.max_us, r.overruns(), f.mean_us,
      r.expected, r.above_period, r.superseded, r.never_delivered, r.stale, r.timeouts,
      r.discarded_stamps, o.path, o.period_us, o.priority, o.cpu.value_or(-1), sender_cpu,
      r.loop_fifo, r.sender_fifo, r.datagram_bytes, r.sender_periods, r.sender_skipped,
      to_micros(r.sender_late.median_ns()), to_micros(r.sender_late.quantile_ns(0.999)),
      to_micros(r.sender_late.max_ns()));
  return j;
}

std::string summary_line(const latency::WakeupResult& r, const latency::LatencyFigures& f,
                         const Options& o, int cpu, int sender_cpu) {
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  char head[256], figures[256], sender[256] = "";
  std::snprintf(head, sizeof head, "%s: %s path, %llu samples at %d us (%llu expected), loop %s",
                kProgram, o.path.c_str(), u(f.samples), o.period_us, u(r.expected),
                policy_of(r.loop_fifo, o.priority, cpu).c_str());
  std::snprintf(figures, sizeof figures,
                ": min %.1f median %.1f p99 %.1f p99.9 %.1f max %.1f us; overruns %llu (%llu "
                "above a period, %llu superseded, %llu never seen)",
                f.min_us, f.median_us, f.p99_us, f.p999_us, f.max_us, u(r.overruns()),
                u(r.above_period), u(r.superseded), u(r.never_delivered));
  if (o.path != "timer") {
    std::snprintf(sender, sizeof sender,
                  "; sender %s, %zu-byte datagrams, woke late by median %.0f p99.9 %.0f max %.0f "
                  "us, skipped %llu periods",
                  policy_of(r.sender_fifo, o.priority, sender_cpu).c_str(), r.datagram_bytes,
                  juggler::hal::to_micros(r.sender_late.median_ns()),
                  juggler::hal::to_micros(r.sender_late.quantile_ns(0.999)),
                  juggler::hal::to_micros(r.sender_late.max_ns()), u(r.sender_skipped));
  }
  return std::string(head) + figures + sender;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App cli{
      "juggler-latency: the loop's wake-up latency as hil/lab run it (a FRI monitoring message "
      "every period from a sender on another CPU, the loop blocked in FriClient::await_state "
      "with the juggler's real-time set-up): from the datagram's kernel receive stamp to "
      "await_state's return. Prints a histogram in cyclictest's -h shape and a summary line."};
  cli.add_option("--period-us", o.period_us, "send period (us, whole ms: 1000-100000)")
      ->check(CLI::Range(1000, 100000));
  cli.add_option("--priority", o.priority, "SCHED_FIFO priority of the loop and the sender")
      ->check(CLI::Range(1, 99));
  cli.add_option("--seconds", o.seconds, "measured time (s)")->check(CLI::Range(1.0, 86400.0));
  cli.add_option("--cpu", o.cpu, "pin the loop to this CPU (default: unpinned)");
  cli.add_option("--sender-cpu", o.sender_cpu,
                 "pin the sender to this CPU (default: another than --cpu)");
  cli.add_option("--json", o.json_file, "write the figures as JSON to FILE");
  cli.add_option("--histogram-us", o.histogram_us,
                 "histogram buckets (1 us each; default: one period)")
      ->check(CLI::Range(1, 100000));
  cli.add_option("--histfile", o.histfile, "write the histogram to FILE instead of stdout");
  cli.add_option("--realtime", o.realtime,
                 "off, try (default: apply what the machine allows, warn of the rest) or enforce")
      ->check(CLI::IsMember({"off", "try", "enforce"}));
  cli.add_option("--path", o.path,
                 "what the loop blocks on: fri (default: FriClient::await_state, the juggler's), "
                 "udp (the same datagrams on a bare socket) or timer (clock_nanosleep, as "
                 "cyclictest)")
      ->check(CLI::IsMember({"fri", "udp", "timer"}));
  if (const auto status =
          juggler::common::parse_command_line(cli, argc, argv, kProgram, [&] { check(o); })) {
    return *status;
  }

  const int cpu = o.cpu.value_or(-1);
  const int sender_cpu = o.sender_cpu.value_or(other_cpu(cpu));
  if (cpu >= 0 && sender_cpu == cpu) {
    std::fprintf(stderr, "%s: the sender shares CPU %d with the loop\n", kProgram, cpu);
  }
  latency::WakeupOptions w;
  w.period_ns = static_cast<juggler::hal::Nanos>(o.period_us) * 1000;
  w.seconds = o.seconds;
  w.path = o.path == "udp"     ? latency::WakePath::kUdp
           : o.path == "timer" ? latency::WakePath::kTimer
                               : latency::WakePath::kFri;
  w.loop = {mode_of(o.realtime), o.priority, cpu, true};
  w.sender = {mode_of(o.realtime), o.priority, sender_cpu, false};

  latency::WakeupResult r;
  try {
    r = latency::measure_wakeup(w);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return juggler::common::kExitFault;
  }
  for (const std::string& warning : r.warnings) {
    std::fprintf(stderr, "%s: realtime (sender): %s\n", kProgram, warning.c_str());
  }

  const latency::LatencyFigures f = latency::figures_of(r.latency_ns);
  const std::string histogram =
      latency::cyclictest_histogram(r, o.histogram_us.value_or(o.period_us));
  if (!o.histfile.empty()) {
    if (!juggler::common::write_file_or_report(o.histfile, histogram, kProgram)) {
      return juggler::common::kExitFault;
    }
  } else {
    std::fputs(histogram.c_str(), stdout);
  }
  std::printf("%s\n", summary_line(r, f, o, cpu, sender_cpu).c_str());
  if (!o.json_file.empty() &&
      !juggler::common::write_file_or_report(
          o.json_file, json_of(r, f, o, sender_cpu).dump(2) + "\n", kProgram)) {
    return juggler::common::kExitFault;
  }
  return juggler::common::kExitOk;
}
