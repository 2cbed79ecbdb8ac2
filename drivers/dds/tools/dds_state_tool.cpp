// juggler-dds-state: the juggler's live state (topic juggler/state, idl/juggler_state.idl) from the
// command line. Not part of the control loop.
//
//   watch [--domain D] [--config XML] [--interface I] [--topic T] [--count N] [--duration-s S]
//         [--silence-s S]
//     prints one line per sample (stdout, line-buffered) and a line for each --silence-s in which
//     nothing arrived; ends after N samples, S seconds or Ctrl-C. Exit 0 if a sample arrived,
//     1 if none, 2 on a DDS failure, 64 on a usage error.
#include <CLI/CLI.hpp>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "juggler/cfg/config.hpp"
#include "juggler/core/estimator.hpp"
#include "juggler/core/supervisor.hpp"
#include "juggler/dds/state_reader.hpp"

namespace {

namespace hal = juggler::hal;

using juggler::dds::DdsParams;
using juggler::dds::DdsStateReader;
using juggler::dds::StateSample;

std::atomic<bool> g_stop{false};
extern "C" void on_interrupt(int) { g_stop.store(true); }

const char* health_name(std::uint8_t h) {
  return h <= static_cast<std::uint8_t>(juggler::core::EstimatorHealth::kReacquiring)
             ? juggler::core::to_string(static_cast<juggler::core::EstimatorHealth>(h))
             : "?";
}

const char* mode_name(std::uint8_t m) {
  return m < juggler::core::kModeKinds
             ? juggler::core::to_string(static_cast<juggler::core::Mode>(m))
             : "?";
}

std::string fault_names(std::uint32_t bits) {
  std::string out;
  for (std::size_t k = 0; k < juggler::core::kFaultKinds && k < 32; ++k) {
    if ((bits >> k & 1U) == 0) continue;
    if (!out.empty()) out.push_back(',');
    out.append(juggler::core::to_string(static_cast<juggler::core::Fault>(k)));
  }
  return out.empty() ? "-" : out;
}

// One sample: the juggler's HAL time (CLOCK_MONOTONIC in hil and lab), the sequence counter, the
// mode, the estimator's health, the ball estimate ("-" without a track), hits, faults.
void print_sample(const StateSample& s) {
  std::printf("t %.6f s  seq %u  %-16s %-11s", hal::to_seconds(s.stamp_ns), s.seq,
              mode_name(s.mode), health_name(s.estimator_health));
  if (s.estimator_health == 0) {
    std::printf("  ball -  v -");
  } else {
    std::printf("  ball %.3f %.3f %.3f m  v %.3f %.3f %.3f m/s", s.ball_position_m[0],
                s.ball_position_m[1], s.ball_position_m[2], s.ball_velocity_mps[0],
                s.ball_velocity_mps[1], s.ball_velocity_mps[2]);
  }
  std::printf("  paddle %.3f %.3f %.3f m  hits %u  obs %u  faults %s\n", s.paddle_position_m[0],
              s.paddle_position_m[1], s.paddle_position_m[2], s.impacts,
              static_cast<unsigned>(s.observations), fault_names(s.fault_bits).c_str());
}

// The shipped loopback XML of the data directory (as `juggler` finds it), else the source tree's.
std::string default_config() {
  try {
    const std::string dir = juggler::cfg::resolve_data_dir("");
    std::error_code ec;
    if (!dir.empty() && std::filesystem::is_regular_file(dir + "/dds/loopback.xml", ec)) {
      return dir + "/dds/loopback.xml";
    }
  } catch (const std::exception&) {
  }
  return DdsParams{}.config_path;
}

int watch(const DdsParams& params, std::uint64_t count, double duration_s, double silence_s) {
  DdsStateReader reader(params);
  reader.configure();
  std::fprintf(stderr,
               "juggler-dds-state: watching %s on DDS domain %u, interface %s (%s); Ctrl-C stops\n",
               params.state_topic.c_str(), params.domain_id, params.network_interface.c_str(),
               params.config_path.c_str());
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto last_news = start;
  double silent_reported_s = 0.0;
  std::uint64_t received = 0;
  StateSample batch[64];
  while (!g_stop.load() && (count == 0 || received < count)) {
    const auto now = Clock::now();
    if (duration_s > 0 && std::chrono::duration<double>(now - start).count() >= duration_s) break;
    const double silent_s = std::chrono::duration<double>(now - last_news).count();
    if (silent_s >= silent_reported_s + silence_s) {
      silent_reported_s += silence_s;
      std::printf("-- nothing on %s (domain %u, interface %s) for %.1f s; %u writer(s) matched\n",
                  params.state_topic.c_str(), params.domain_id, params.network_interface.c_str(),
                  silent_reported_s, reader.matched_writers());
    }
    if (!reader.wait(100'000'000)) continue;
    const int n = reader.take(batch);
    if (n < 0) throw std::runtime_error("dds_take (state) failed");
    for (int i = 0; i < n && (count == 0 || received < count); ++i) {
      print_sample(batch[i]);
      ++received;
    }
    if (n > 0) {
      last_news = Clock::now();
      silent_reported_s = 0.0;
    }
  }
  std::fprintf(stderr, "juggler-dds-state: %llu samples\n",
               static_cast<unsigned long long>(received));
  return received > 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // live: each line as it is printed, through a pipe too
  CLI::App app{"juggler-dds-state: the juggler's state on its DDS topic (hil.dds.state_topic)"};
  app.require_subcommand(1);
  CLI::App* w = app.add_subcommand(
      "watch",
      "print one line per state sample: time, seq, mode, estimator health, ball estimate, "
      "paddle, hits, observations, faults; and a line when nothing arrives");
  DdsParams params;
  params.config_path = default_config();
  std::uint64_t count = 0;
  double duration_s = 0, silence_s = 2.0;
  w->add_option("--domain", params.domain_id, "DDS domain (hil.dds.domain)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  w->add_option("--config", params.config_path, "Cyclone XML with ${JUGGLER_DDS_INTERFACE}")
      ->capture_default_str();
  w->add_option("--interface", params.network_interface, "network interface put into the XML")
      ->capture_default_str();
  w->add_option("--topic", params.state_topic, "state topic (hil.dds.state_topic)")
      ->capture_default_str();
  w->add_option("--count", count, "stop after this many samples (0: no limit)")
      ->capture_default_str();
  w->add_option("--duration-s", duration_s, "stop after this long (0: until Ctrl-C)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  w->add_option("--silence-s", silence_s, "print a line after each this long without a sample")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 64;
  }
  try {
    return watch(params, count, duration_s, silence_s);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "juggler-dds-state: %s\n", e.what());
    return 2;
  }
}
