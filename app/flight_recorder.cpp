#include "flight_recorder.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "juggler/core/supervisor.hpp"
#include "telemetry_log.hpp"

namespace juggler::app {
namespace {

constexpr auto kPoll = std::chrono::milliseconds(2);  // the dump thread's wait for a trigger

std::atomic<int> g_dump_signals{0};
static_assert(std::atomic<int>::is_always_lock_free);  // safe in a signal handler
extern "C" void on_dump_signal(int) { g_dump_signals.fetch_add(1); }

// The fault kinds in `bits` by name, '|'-separated; "none" without one.
std::string fault_names(std::uint32_t bits) {
  std::string out;
  for (std::size_t k = 0; k < core::kFaultKinds; ++k) {
    if (((bits >> k) & 1u) == 0) continue;
    if (!out.empty()) out += '|';
    out += core::to_string(static_cast<core::Fault>(k));
  }
  return out.empty() ? "none" : out;
}

double micros_or_nan(std::int64_t ns) { return ns < 0 ? std::nan("") : hal::to_micros(ns); }

}  // namespace

const char* to_string(DumpTrigger t) noexcept {
  switch (t) {
    case DumpTrigger::kFault: return "fault";
    case DumpTrigger::kStop: return "stop";
    case DumpTrigger::kSignal: return "sigusr1";
  }
  return "?";
}

FlightRecorder::FlightRecorder(std::size_t cycles, const std::string& dir,
                               const core::RobotModel& model, double axis_x_m, double axis_y_m,
                               double period_s, bool monotonic_stamp)
    : cycles_(cycles),
      capacity_(2 * cycles),
      dir_(dir),
      model_(model),
      axis_x_m_(axis_x_m),
      axis_y_m_(axis_y_m),
      period_s_(period_s),
      monotonic_stamp_(monotonic_stamp),
      // Value-initialised: every page written now, so the loop never faults one in (mlockall
      // keeps them).
      ring_(std::make_unique<FlightRow[]>(capacity_)),
      snapshot_(std::make_unique<FlightRow[]>(cycles_)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) {
    throw std::runtime_error("flight recorder: cannot create directory " + dir_ + ": " +
                             ec.message());
  }
  signals_seen_ = DumpSignalScope::count();
  thread_ = std::thread([this] { run(); });
}

FlightRecorder::~FlightRecorder() { stop(); }

void FlightRecorder::record(const hal::TelemetryRow& row, bool arrived) noexcept {
  const std::uint64_t cycle = head_.load(std::memory_order_relaxed);
  const std::uint32_t new_faults = row.cycle.faults & ~faults_seen_;
  FlightRow& slot = ring_[cycle % capacity_];
  slot.row = row;
  slot.cycle = cycle;
  slot.new_faults = new_faults;
  slot.arrived = arrived;
  head_.store(cycle + 1, std::memory_order_release);

  faults_seen_ |= row.cycle.faults;
  const bool stop = row.cycle.mode == static_cast<std::uint8_t>(core::Mode::kStop);
  const int signals = DumpSignalScope::count();
  Trigger t{cycle, new_faults, DumpTrigger::kFault};
  bool fire = new_faults != 0;
  if (!fire && stop && !stop_seen_) {
    t.kind = DumpTrigger::kStop;
    fire = true;
  }
  if (!fire && signals != signals_seen_) {
    t.kind = DumpTrigger::kSignal;
    fire = true;
  }
  stop_seen_ = stop_seen_ || stop;
  // A signal is taken by its dump or, in a cycle with another trigger, folded into that one.
  signals_seen_ = signals;
  if (fire) {
    ++triggers_total_;
    (void)triggers_.push(t);  // full: counted by the queue, never waited for
  }
}

void FlightRecorder::stop() {
  if (!thread_.joinable()) return;
  stop_.store(true);
  thread_.join();
}

std::string FlightRecorder::file() const {
  const std::lock_guard<std::mutex> lock(file_mutex_);
  return fault_file_.empty() ? file_ : fault_file_;
}

void FlightRecorder::run() {
  Trigger t{};
  for (;;) {
    const bool stopping = stop_.load();  // read first: a trigger queued before it is dumped
    while (triggers_.pop(t)) dump(t);
    if (stopping) break;
    std::this_thread::sleep_for(kPoll);
  }
}

void FlightRecorder::dump(const Trigger& t) {
  // The window: the `cycles_` rows up to the trigger's, copied while the loop goes on writing
  // the ring's other half.
  const std::uint64_t first = t.cycle + 1 >= cycles_ ? t.cycle + 1 - cycles_ : 0;
  const auto n = static_cast<std::size_t>(t.cycle + 1 - first);
  for (std::size_t i = 0; i < n; ++i) snapshot_[i] = ring_[(first + i) % capacity_];
  std::atomic_thread_fence(std::memory_order_acquire);
  // A row the loop may have begun to overwrite meanwhile (cycle c's slot is reused by cycle
  // c + capacity_, which may be in progress while head_ reads c + capacity_) is left out.
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  std::size_t skip = 0;
  while (skip < n && (first + skip + capacity_ <= head || snapshot_[skip].cycle != first + skip)) {
    ++skip;
  }
  rows_lost_.fetch_add(skip);

  const std::uint64_t index = dumps_.load() + failures_.load() + 1;
  const std::string path =
      (std::filesystem::path(dir_) /
       ("flight-recorder-" + std::to_string(index) + "-" + to_string(t.kind) + ".csv"))
          .string();
  std::FILE* f = std::fopen(path.c_str(), "w");
  bool ok = f != nullptr;
  if (ok) {
    TelemetryCsv csv(model_, axis_x_m_, axis_y_m_, period_s_, monotonic_stamp_);
    std::fputs("cycle,state,", f);
    csv.write_header(f);
    std::fputs(",wake_us,busy_us,answer_us,fault,new_fault\n", f);
    for (std::size_t i = skip; i < n; ++i) {
      const FlightRow& r = snapshot_[i];
      std::fprintf(f, "%llu,%d,", static_cast<unsigned long long>(r.cycle), r.arrived ? 1 : 0);
      csv.write_row(f, r.row);
      std::fprintf(f, ",%.12g,%.12g,%.12g,%s,%s\n", micros_or_nan(r.row.cycle.wake_ns),
                   micros_or_nan(r.row.cycle.busy_ns), micros_or_nan(r.row.cycle.answer_ns),
                   fault_names(r.row.cycle.faults).c_str(),
                   r.new_faults == 0 ? "none" : fault_names(r.new_faults).c_str());
    }
    ok = std::ferror(f) == 0;
    ok = std::fclose(f) == 0 && ok;
  }
  const std::string trigger = t.kind == DumpTrigger::kFault
                                  ? std::string("fault ") + fault_names(t.faults)
                                  : std::string(to_string(t.kind));
  if (!ok) {
    failures_.fetch_add(1);
    std::fprintf(stderr, "juggler: flight recorder: cannot write %s (%s): %s\n", path.c_str(),
                 trigger.c_str(), std::strerror(errno));
    return;
  }
  dumps_.fetch_add(1);
  {
    const std::lock_guard<std::mutex> lock(file_mutex_);
    file_ = path;
    if (t.kind == DumpTrigger::kFault && fault_file_.empty()) fault_file_ = path;
  }
  std::fprintf(stderr, "juggler: flight recorder: %zu cycles up to cycle %llu (%s) in %s\n",
               n - skip, static_cast<unsigned long long>(t.cycle), trigger.c_str(), path.c_str());
}

DumpSignalScope::DumpSignalScope() {
  g_dump_signals.store(0);
  struct sigaction action {};
  action.sa_handler = on_dump_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  (void)::sigaction(SIGUSR1, &action, nullptr);
}

// Ignored from here on, not the default action: a SIGUSR1 that comes as a run ends (while its
// summary and files are written) must not end the process.
DumpSignalScope::~DumpSignalScope() { std::signal(SIGUSR1, SIG_IGN); }

int DumpSignalScope::count() noexcept { return g_dump_signals.load(std::memory_order_relaxed); }

}  // namespace juggler::app
