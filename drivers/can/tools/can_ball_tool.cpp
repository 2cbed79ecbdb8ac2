// juggler-can-ball: the CAN ball protocol from the command line, for bringing up a tracker and for
// the VM tests (docs/can.md). Not part of the control loop. JSON lines on stdout.
//
//   listen --interface IF [--count N] [--seconds S] [--tracker-id N]... [--id-base B]
//          [--no-kernel-filter] [--silent-timeout-s T] [--max-age-s A] [--pair-window-s W]
//          [--max-abs-position-m M]
//          [--min-quality-pct Q]
//       one object per decoded sample, then one summary object (every verdict and fault counter);
//       exit 0, or 1 when --count was given and fewer samples arrived
//   send   --interface IF --position X,Y,Z [--tracker-id N] [--count N] [--rate-hz R]
//          [--step-m DX,DY,DZ] [--sigma-m S] [--age-s A] [--quality-pct Q] [--id-base B]
//       sends the sample (plus k times the step for the k-th) through the emulator's encoder;
//       one summary object; exit 0 when every sample was queued
#include <CLI/CLI.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "juggler/can/ball_publisher.hpp"
#include "juggler/can/ball_source.hpp"
#include "juggler/core/alloc_guard.hpp"
#include "juggler/platform/monotonic_clock.hpp"

namespace {

using namespace juggler;
using can::Verdict;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

bool parse_vec3(const std::string& text, double out[3]) {
  double v[3];
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3) return false;
  for (int i = 0; i < 3; ++i) out[i] = v[i];
  return true;
}

bool parse_id(const std::string& text, std::uint32_t& out) {
  try {
    std::size_t end = 0;
    const unsigned long v = std::stoul(text, &end, 0);
    if (end != text.size() || v > 0x7FF) return false;
    out = static_cast<std::uint32_t>(v);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

std::uint64_t g_poll_allocations = 0;

void print_summary(const can::CanBallSource& src, std::uint64_t printed, double seconds) {
  const can::AssemblerCounters& c = src.counters();
  const can::SourceCounters& s = src.source_counters();
  std::printf(
      "{\"summary\": true, \"samples\": %llu, \"seconds\": %.3f, \"frames\": %llu, \"rejected\": "
      "%llu",
      static_cast<unsigned long long>(printed), seconds, static_cast<unsigned long long>(c.frames),
      static_cast<unsigned long long>(c.rejected()));
  std::printf(", \"verdicts\": {");
  for (std::size_t i = 0; i < can::kVerdictCount; ++i) {
    std::printf("%s\"%s\": %llu", i ? ", " : "", can::to_string(static_cast<Verdict>(i)),
                static_cast<unsigned long long>(c.by_verdict[i]));
  }
  std::printf("}, \"faults\": {");
  for (std::size_t i = 0; i < can::kCanFaultCount; ++i) {
    std::printf("%s\"%s\": %llu", i ? ", " : "", can::to_string(static_cast<can::CanFault>(i)),
                static_cast<unsigned long long>(s.faults[i]));
  }
  std::printf(
      "}, \"error_frames\": %llu, \"bus_off\": %s, \"kernel_dropped\": %llu, \"read_errors\": %llu",
      static_cast<unsigned long long>(s.error_frames), src.bus_off() ? "true" : "false",
      static_cast<unsigned long long>(s.kernel_dropped),
      static_cast<unsigned long long>(s.read_errors));
  std::printf(
      ", \"lost_samples\": %llu, \"resyncs\": %llu, \"silent_timeouts\": %llu, \"silent\": [",
      static_cast<unsigned long long>(c.lost_samples), static_cast<unsigned long long>(c.resyncs),
      static_cast<unsigned long long>(c.silent_timeouts));
  bool first = true;
  for (const can::TrackerState& t : src.assembler().trackers()) {
    if (!t.silent) continue;
    std::printf("%s%u", first ? "" : ", ", t.tracker_id);
    first = false;
  }
  // Heap allocations inside poll (the loop's call), counted by the project's malloc guard, whose
  // self-test says whether it counts at all in this program.
  std::printf("], \"poll_heap_allocations\": %llu, \"alloc_guard_works\": %s}\n",
              static_cast<unsigned long long>(g_poll_allocations),
              core::alloc::hooked() && core::alloc::self_test() ? "true" : "false");
  std::fflush(stdout);
}

int listen(can::CanParams params, std::uint64_t count, double seconds) {
  platform::MonotonicClock clock;
  can::CanBallSource src(params, clock);
  src.configure();
  src.activate();
  const hal::Nanos start = clock.now();
  const hal::Nanos end = seconds > 0 ? start + hal::to_nanos(seconds) : -1;
  std::array<can::CanSample, 32> buf{};
  std::uint64_t printed = 0;
  int status = 0;
  while (!g_stop.load() && (count == 0 || printed < count)) {
    const hal::Nanos now = clock.now();
    if (end >= 0 && now >= end) break;
    const hal::Nanos wait_ns = end >= 0 ? std::min<hal::Nanos>(end - now, 10'000'000) : 10'000'000;
    (void)src.wait(wait_ns);
    int n = 0;
    {
      const std::uint64_t before = core::alloc::count();
      core::alloc::Scope scope;
      n = src.poll_samples(buf);
      g_poll_allocations += core::alloc::count() - before;
    }
    if (n < 0) {
      std::fprintf(stderr, "juggler-can-ball: %s: %s\n", params.interface.c_str(),
                   src.bus_off() ? "the controller went bus-off" : "read failed (interface down?)");
      status = 2;
      break;
    }
    for (int i = 0; i < n && (count == 0 || printed < count); ++i) {
      const can::CanSample& s = buf[static_cast<std::size_t>(i)];
      std::printf(
          "{\"tracker_id\": %u, \"counter\": %u, \"seq\": %u, \"position_m\": [%.4f, %.4f, %.4f], "
          "\"sigma_m\": %.5f, \"quality_pct\": %u, \"age_at_send_s\": %.5f, "
          "\"capture_ns\": %lld, \"receive_ns\": %lld}\n",
          s.tracker_id, s.counter, s.obs.seq, s.obs.position_m[0], s.obs.position_m[1],
          s.obs.position_m[2], static_cast<double>(s.obs.sigma_m), s.quality_pct,
          hal::to_seconds(s.age_at_send_ns), static_cast<long long>(s.obs.capture_stamp_ns),
          static_cast<long long>(s.receive_ns));
      ++printed;
    }
    std::fflush(stdout);
  }
  // Let the silence clock see the end of the run, too.
  (void)src.poll_samples(std::span<can::CanSample>());
  print_summary(src, printed, hal::to_seconds(clock.now() - start));
  if (status == 0 && count > 0 && printed < count) status = 1;
  return status;
}

int send(const can::CanPublisherParams& params, can::TrackerSample sample, const double step[3],
         std::uint64_t count, double rate_hz) {
  can::CanBallPublisher pub(params);
  pub.configure();
  const auto period = std::chrono::nanoseconds(hal::to_nanos(1.0 / rate_hz));
  auto next = std::chrono::steady_clock::now();
  double p0[3] = {sample.position_m[0], sample.position_m[1], sample.position_m[2]};
  std::uint64_t k = 0;
  for (; k < count && !g_stop.load(); ++k) {
    for (int i = 0; i < 3; ++i) sample.position_m[i] = p0[i] + static_cast<double>(k) * step[i];
    (void)pub.publish(sample);
    next += period;
    std::this_thread::sleep_until(next);
  }
  std::printf(
      "{\"summary\": true, \"sent\": %llu, \"failed\": %llu, \"tracker_id\": %u, \"id_base\": "
      "%u}\n",
      static_cast<unsigned long long>(pub.published()),
      static_cast<unsigned long long>(pub.failed()), params.tracker_id, params.id_base);
  return pub.failed() == 0 && k == count ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"juggler-can-ball: listen to or send the CAN ball protocol (docs/can.md)"};
  app.require_subcommand(1);
  std::string interface = "vcan0", id_base_text = "0x300";

  can::CanParams lp;
  std::vector<std::uint32_t> trackers;
  std::uint64_t listen_count = 0;
  double listen_seconds = 0, silent_s = 0.1, max_age_s = 0.1, pair_s = 0.1, max_abs_m = 3.0;
  int min_quality = 1;
  bool no_filter = false;
  CLI::App* l =
      app.add_subcommand("listen", "print each decoded sample (JSON lines), then the counters");
  l->add_option("--interface", interface, "CAN interface")->required();
  l->add_option("--count", listen_count, "stop after N samples (0: no limit)");
  l->add_option("--seconds", listen_seconds, "stop after S seconds (0: until Ctrl-C)");
  l->add_option("--tracker-id", trackers, "tracker ids to listen to (default 1; repeatable)");
  l->add_option("--id-base", id_base_text, "the protocol's base id (default 0x300)");
  l->add_flag("--no-kernel-filter", no_filter, "take every frame; count unknown ids");
  l->add_option("--silent-timeout-s", silent_s, "a tracker without frames this long is silent");
  l->add_option("--max-age-s", max_age_s, "older samples are stale");
  l->add_option("--pair-window-s", pair_s, "the longest a BallPos waits for its BallStatus");
  l->add_option("--max-abs-position-m", max_abs_m, "workspace box (default 3.0)");
  l->add_option("--min-quality-pct", min_quality, "lower quality is rejected (default 1)")
      ->check(CLI::Range(1, 100));

  can::CanPublisherParams pp;
  std::string position_text, step_text = "0,0,0";
  std::uint64_t send_count = 1;
  double rate_hz = 200, sigma_m = 0.0015, age_s = 0.01;
  int quality = 100;
  CLI::App* s = app.add_subcommand("send", "send a sample through the emulator's encoder");
  s->add_option("--interface", interface, "CAN interface")->required();
  s->add_option("--position", position_text, "X,Y,Z in metres")->required();
  s->add_option("--tracker-id", pp.tracker_id, "tracker id 0..15 (default 1)");
  s->add_option("--count", send_count, "samples to send (default 1)");
  s->add_option("--rate-hz", rate_hz, "samples per second (default 200)")
      ->check(CLI::PositiveNumber);
  s->add_option("--step-m", step_text, "DX,DY,DZ added per sample (default 0,0,0)");
  s->add_option("--sigma-m", sigma_m, "sigma sent (default 0.0015)");
  s->add_option("--age-s", age_s, "age at send (default 0.01)");
  s->add_option("--quality-pct", quality, "quality sent, 0..100 (default 100)")
      ->check(CLI::Range(0, 100));
  s->add_option("--id-base", id_base_text, "the protocol's base id (default 0x300)");
  CLI11_PARSE(app, argc, argv);

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::uint32_t id_base = 0;
  if (!parse_id(id_base_text, id_base) || !can::valid_id_base(id_base)) {
    std::fprintf(stderr,
                 "juggler-can-ball: --id-base: expected an even 11-bit id at most 0x7E0, got %s\n",
                 id_base_text.c_str());
    return 64;
  }
  try {
    if (l->parsed()) {
      lp.interface = interface;
      lp.kernel_filter = !no_filter;
      lp.check.id_base = id_base;
      lp.check.silent_timeout_ns = hal::to_nanos(silent_s);
      lp.check.max_age_ns = hal::to_nanos(max_age_s);
      lp.check.pair_window_ns = hal::to_nanos(pair_s);
      lp.check.max_abs_position_m = max_abs_m;
      lp.check.min_quality_pct = static_cast<std::uint8_t>(min_quality);
      if (trackers.empty()) trackers.push_back(1);
      if (trackers.size() > can::kMaxTrackers) {
        std::fprintf(stderr, "juggler-can-ball: --tracker-id: at most 8\n");
        return 64;
      }
      lp.check.tracker_count = trackers.size();
      for (std::size_t i = 0; i < trackers.size(); ++i) lp.check.tracker_ids[i] = trackers[i];
      if (const char* why = can::invalid_params(lp.check); why[0] != '\0') {
        std::fprintf(stderr, "juggler-can-ball: %s\n", why);
        return 64;
      }
      return listen(lp, listen_count, listen_seconds);
    }
    can::TrackerSample sample;
    double step[3] = {0, 0, 0};
    if (!parse_vec3(position_text, sample.position_m)) {
      std::fprintf(stderr, "juggler-can-ball: --position: expected X,Y,Z, got %s\n",
                   position_text.c_str());
      return 64;
    }
    if (!parse_vec3(step_text, step)) {
      std::fprintf(stderr, "juggler-can-ball: --step-m: expected DX,DY,DZ, got %s\n",
                   step_text.c_str());
      return 64;
    }
    pp.interface = interface;
    pp.id_base = id_base;
    sample.sigma_m = sigma_m;
    sample.age_ns = hal::to_nanos(age_s);
    sample.quality_pct = static_cast<std::uint8_t>(quality);
    return send(pp, sample, step, send_count, rate_hz);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-can-ball: %s\n", e.what());
    return 2;
  }
}
