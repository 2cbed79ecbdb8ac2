#pragma once
// The loop's own per-cycle timing on a real-time arm (`hil`, `lab`), in fixed storage: wake-up
// latency, busy time and answer time as histograms, and the answers that missed the period.
#include <cstdint>
#include <map>
#include <string>

#include "juggler/hal/latency_histogram.hpp"
#include "juggler/hal/telemetry.hpp"

namespace juggler::app {

class LoopTiming {
 public:
  /// `period_ns`: the arm's send period, the answer's deadline from the state's arrival.
  explicit LoopTiming(hal::Nanos period_ns) noexcept : period_ns_(period_ns) {}

  /// One cycle whose state arrived (its record's wake_ns, busy_ns, answer_ns); a cycle whose
  /// arrival is unknown (wake_ns < 0) is not timed. Loop thread; never allocates.
  void add(const hal::CycleRecord& cycle) noexcept {
    if (cycle.wake_ns < 0) return;
    wake_.add(cycle.wake_ns);
    busy_.add(cycle.busy_ns);
    answer_.add(cycle.answer_ns);
    if (cycle.answer_ns > period_ns_) ++missed_;
  }

  /// The summary's `loop_*` figures (README), microseconds and counts.
  [[nodiscard]] std::map<std::string, double> figures() const {
    std::map<std::string, double> out;
    const auto put = [&out](const char* name, const hal::LatencyHistogram& h) {
      const std::string base = std::string("loop_") + name;
      out[base + "_median_us"] = hal::to_micros(h.median_ns());
      out[base + "_p99_us"] = hal::to_micros(h.p99_ns());
      out[base + "_max_us"] = hal::to_micros(h.max_ns());
    };
    put("wake", wake_);
    put("busy", busy_);
    put("answer", answer_);
    out["loop_timed_cycles"] = static_cast<double>(wake_.count());
    out["loop_answers_missed_period"] = static_cast<double>(missed_);
    return out;
  }

 private:
  hal::Nanos period_ns_;
  hal::LatencyHistogram wake_, busy_, answer_;
  std::uint64_t missed_ = 0;
};

}  // namespace juggler::app
