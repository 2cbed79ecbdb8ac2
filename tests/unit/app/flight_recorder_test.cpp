// The flight recorder (README, "The flight recorder"): the last N cycles in order across the
// ring's wrap-around, a dump per trigger (a new fault, STOP, SIGUSR1) named after it, the loop's
// side allocation-free, and triggers beyond the queue counted, never waited for.
#include "flight_recorder.hpp"

#include <gtest/gtest.h>

#include <csignal>
#include <string>

#include "juggler/core/alloc_guard.hpp"
#include "telemetry_test_support.hpp"

namespace juggler::app {
namespace {

namespace fs = std::filesystem;
using test_support::Csv;
using test_support::iiwa7;
using test_support::read_csv;
using test_support::row_at;

constexpr hal::Nanos kPeriod = 1'000'000;

fs::path scratch_dir() { return juggler::testing::scratch_dir("juggler_flight_recorder_tests"); }

hal::TelemetryRow cycle_row(std::uint64_t k, core::Mode mode = core::Mode::kJuggling,
                            std::uint32_t faults = 0) {
  hal::TelemetryRow r =
      row_at(0, static_cast<hal::Nanos>(k + 1) * kPeriod, mode, core::EstimatorHealth::kTracking);
  r.cycle.seq = static_cast<std::uint32_t>(k);
  r.cycle.faults = faults;
  r.cycle.wake_ns = 40'000;
  r.cycle.busy_ns = 5'000;
  r.cycle.answer_ns = 50'000;
  return r;
}

std::uint32_t bit(core::Fault f) { return 1u << static_cast<unsigned>(f); }

TEST(FlightRecorder, KeepsTheLastCyclesInOrderAcrossTheWrapAround) {
  const fs::path dir = scratch_dir();
  DumpSignalScope signal;
  FlightRecorder recorder(8, dir.string(), iiwa7(), 0.88, 0.0, 0.001, true);
  for (std::uint64_t k = 0; k < 37; ++k) {  // the 16-row ring wraps twice
    if (k == 36) std::raise(SIGUSR1);       // counted, not the default action (an exit)
    recorder.record(cycle_row(k), k % 5 != 0);
  }
  recorder.stop();
  const fs::path file = dir / "flight-recorder-1-sigusr1.csv";
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(recorder.file(), file.string());
  EXPECT_EQ(recorder.dumps(), 1U);
  EXPECT_EQ(recorder.rows_lost(), 0U);
  const Csv csv = read_csv(file);
  ASSERT_GE(csv.header.size(), 4U);
  EXPECT_EQ(std::vector<std::string>(csv.header.begin(), csv.header.begin() + 4),
            (std::vector<std::string>{"cycle", "state", "t_s", "stamp_s"}));
  EXPECT_EQ(csv.header.back(), "new_fault");
  ASSERT_EQ(csv.rows.size(), 8U);
  for (std::size_t i = 0; i < 8; ++i) {
    const std::uint64_t k = 29 + i;  // cycles 29 .. 36, oldest first
    EXPECT_EQ(csv.rows[i].at("cycle"), std::to_string(k));
    EXPECT_EQ(csv.rows[i].at("state"), k % 5 != 0 ? "1" : "0");
    EXPECT_DOUBLE_EQ(std::stod(csv.rows[i].at("t_s")), static_cast<double>(k + 1) * 1e-3);
    EXPECT_EQ(csv.rows[i].at("mode"), "JUGGLING");
    EXPECT_EQ(csv.rows[i].at("fault"), "none");
    EXPECT_DOUBLE_EQ(std::stod(csv.rows[i].at("wake_us")), 40.0);
    EXPECT_DOUBLE_EQ(std::stod(csv.rows[i].at("answer_us")), 50.0);
  }
}

TEST(FlightRecorder, DumpsOnANewFaultAndOnStopAndNamesTheFaultsDump) {
  const fs::path dir = scratch_dir();
  DumpSignalScope signal;
  FlightRecorder recorder(100, dir.string(), iiwa7(), 0.88, 0.0, 0.001, true);
  const std::uint32_t timeout = bit(core::Fault::kArmTimeout);
  const std::uint32_t both = timeout | bit(core::Fault::kSessionLost);
  for (std::uint64_t k = 0; k < 10; ++k) recorder.record(cycle_row(k), true);
  recorder.record(cycle_row(10, core::Mode::kHold, timeout), false);  // a fault: dump 1
  recorder.record(cycle_row(11, core::Mode::kHold, timeout), false);  // latched: no dump
  recorder.record(cycle_row(12, core::Mode::kHold, both), false);     // a new one: dump 2
  recorder.record(cycle_row(13, core::Mode::kStop, both), false);     // STOP: dump 3
  recorder.record(cycle_row(14, core::Mode::kStop, both), false);     // still STOP: none
  recorder.stop();
  EXPECT_EQ(recorder.triggers(), 3U);
  EXPECT_EQ(recorder.dumps(), 3U);
  const fs::path first = dir / "flight-recorder-1-fault.csv";
  EXPECT_EQ(recorder.file(), first.string());  // the first fault's, not the last dump
  ASSERT_TRUE(fs::exists(dir / "flight-recorder-2-fault.csv"));
  ASSERT_TRUE(fs::exists(dir / "flight-recorder-3-stop.csv"));
  const Csv csv = read_csv(first);
  ASSERT_EQ(csv.rows.size(), 11U);  // every cycle so far, the fault's last
  EXPECT_EQ(csv.rows.front().at("cycle"), "0");
  EXPECT_EQ(csv.rows.back().at("cycle"), "10");
  EXPECT_EQ(csv.rows.back().at("new_fault"), "arm_timeout");
  EXPECT_EQ(csv.rows.back().at("fault"), "arm_timeout");
  EXPECT_EQ(csv.rows.back().at("state"), "0");
  EXPECT_EQ(csv.rows.back().at("mode"), "HOLD");
  EXPECT_EQ(csv.rows.back().at("faults"), std::to_string(timeout));
  const Csv second = read_csv(dir / "flight-recorder-2-fault.csv");
  ASSERT_EQ(second.rows.size(), 13U);
  EXPECT_EQ(second.rows.back().at("new_fault"), "session_lost");
  EXPECT_EQ(second.rows.back().at("fault"), "arm_timeout|session_lost");
  EXPECT_EQ(read_csv(dir / "flight-recorder-3-stop.csv").rows.back().at("mode"), "STOP");
}

TEST(FlightRecorder, TheLoopsSideAllocatesNothing) {
  ASSERT_TRUE(core::alloc::hooked());
  const fs::path dir = scratch_dir();
  DumpSignalScope signal;
  FlightRecorder recorder(50, dir.string(), iiwa7(), 0.88, 0.0, 0.001, true);
  const hal::TelemetryRow quiet = cycle_row(0);
  const hal::TelemetryRow faulted = cycle_row(0, core::Mode::kStop, bit(core::Fault::kStateGap));
  const std::uint64_t before = core::alloc::count();
  {
    core::alloc::Scope counted;
    for (std::uint64_t k = 0; k < 500; ++k) recorder.record(k < 400 ? quiet : faulted, true);
    std::raise(SIGUSR1);
    recorder.record(faulted, true);
  }
  EXPECT_EQ(core::alloc::count() - before, 0U);
  recorder.stop();
  EXPECT_EQ(recorder.triggers(), 2U);  // the fault with STOP in one cycle, then the signal
  EXPECT_EQ(recorder.dumps(), 2U);
}

TEST(FlightRecorder, TriggersBeyondTheQueueAreCountedNotWaitedFor) {
  const fs::path dir = scratch_dir();
  DumpSignalScope signal;
  FlightRecorder recorder(2000, dir.string(), iiwa7(), 0.88, 0.0, 0.001, true);
  // A signal every cycle, faster than any dump is written: the loop goes on, the queue keeps
  // at most kTriggerQueue, the rest are counted.
  for (std::uint64_t k = 0; k < 200; ++k) {
    std::raise(SIGUSR1);
    recorder.record(cycle_row(k), true);
  }
  recorder.stop();
  EXPECT_EQ(recorder.triggers(), 200U);
  EXPECT_EQ(recorder.dumps() + recorder.triggers_dropped(), 200U);
  EXPECT_GE(recorder.dumps(), FlightRecorder::kTriggerQueue);
  EXPECT_EQ(recorder.dump_failures(), 0U);
}

TEST(FlightRecorder, ADirectoryThatCannotBeMadeIsOneLine) {
  const fs::path dir = scratch_dir();
  std::ofstream(dir / "file") << "x";
  try {
    FlightRecorder recorder(10, (dir / "file" / "sub").string(), iiwa7(), 0.88, 0.0, 0.001, true);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("flight recorder: cannot create directory ", 0), 0U)
        << e.what();
  }
}

}  // namespace
}  // namespace juggler::app
