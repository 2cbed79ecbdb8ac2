// The composition root: deployments are picked by `deployment:` through the registry, their
// lifecycle is driven and its failures are one line naming the backend, telemetry reaches every
// consumer through the sink, and a deployment without ground truth is scored from the estimate.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "cli.hpp"
#include "deployments.hpp"
#include "fake_hal.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/core/reach.hpp"
#include "juggler/platform/realtime.hpp"
#include "juggler/sim/deployment.hpp"
#include "run.hpp"
#include "scratch_dir.hpp"
#include "telemetry.hpp"

namespace juggler::app {
namespace {

namespace fs = std::filesystem;

const std::string kSimYaml = JUGGLER_SOURCE_DIR "/cfg/sim.yaml";

using juggler::testing::write;

fs::path scratch_dir() { return juggler::testing::scratch_dir("juggler_app_tests"); }

// ---- A tiny backend registered only here: the test rig ------------------------------------------
// `rig: {fail_at: configure|consumers|period|activate|never}` (consumers: its telemetry consumers
// cannot be opened, as a DDS state writer might fail; period: its arm reports no send period); its
// arm is the test FakeArm (follows commands exactly), its ball the scripted FakeBall, its clock the
// fake clock. No ground truth.

struct RigSettings final : cfg::BackendSettings {
  std::string fail_at = "never";
};

struct RigLog {
  int configured = 0, activated = 0, deactivated = 0;
};
RigLog g_rig;

class RigArm final : public hal::Arm {
 public:
  RigArm(testing::FakeClock& clock, const hal::Vec7& q0, std::string fail_at)
      : inner_(clock, 1'000'000, q0), fail_at_(std::move(fail_at)) {}
  void configure() override {
    if (fail_at_ == "configure") {
      throw std::runtime_error("no controller answers at 192.0.2.1:30200\n(timed out after 1 s)");
    }
    ++g_rig.configured;
  }
  void activate() override {
    if (fail_at_ == "activate") throw std::runtime_error("the controller refused commanding");
    ++g_rig.activated;
  }
  void deactivate() override { ++g_rig.deactivated; }
  hal::Status await_state(hal::ArmState& out, hal::Nanos deadline) noexcept override {
    return inner_.await_state(out, deadline);
  }
  hal::Status send(const hal::ArmCommand& cmd) noexcept override { return inner_.send(cmd); }
  hal::Nanos period() const noexcept override { return fail_at_ == "period" ? 0 : inner_.period(); }

 private:
  testing::FakeArm inner_;
  std::string fail_at_;
};

class RigDeployment final : public hal::Deployment {
 public:
  RigDeployment(const core::RobotModel& model, const RigSettings& s)
      : arm_(clock_, hal::Vec7::from(model.q_home_rad), s.fail_at),
        ball_(clock_, 0.88, 0.0, 1.0, 0.2),
        fail_at_(s.fail_at) {}
  std::string_view backend() const noexcept override { return "rig"; }
  hal::Arm& arm() noexcept override { return arm_; }
  hal::BallSource& ball() noexcept override { return ball_; }
  const hal::Clock& clock() const noexcept override { return clock_; }
  std::vector<hal::TelemetryConsumer*> telemetry_consumers() override {
    if (fail_at_ == "consumers") throw std::runtime_error("dds_create_writer (state): Error");
    return {};
  }
  std::vector<std::pair<std::string, double>> statistics() const override {
    return {{"rig_figure", 42.0}};
  }

 private:
  testing::FakeClock clock_;
  RigArm arm_;
  testing::FakeBall ball_;
  std::string fail_at_;
};

cfg::DeploymentRegistry registry_with_rig() {
  cfg::DeploymentRegistry registry = standard_deployments();
  registry.add({"rig",
                [](cfg::Map& section, const cfg::Config&) {
                  auto s = std::make_shared<RigSettings>();
                  section.choice("fail_at", s->fail_at,
                                 {{"configure", "configure"},
                                  {"consumers", "consumers"},
                                  {"period", "period"},
                                  {"activate", "activate"},
                                  {"never", "never"}},
                                 cfg::Presence::kOptional);
                  return std::shared_ptr<const cfg::BackendSettings>(s);
                },
                [](const cfg::Config& c) -> std::unique_ptr<hal::Deployment> {
                  return std::make_unique<RigDeployment>(c.robot,
                                                         cfg::backend_settings<RigSettings>(c));
                },
                nullptr});
  return registry;
}

// Runs the command line; returns the exit status and what went to stderr.
struct CliResult {
  int status;
  std::string err;
};
CliResult run_cli(std::vector<std::string> args, const cfg::DeploymentRegistry& registry) {
  args.insert(args.begin(), "juggler");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  ::testing::internal::CaptureStderr();
  ::testing::internal::CaptureStdout();
  const int status = juggler_main(static_cast<int>(argv.size()), argv.data(), registry);
  (void)::testing::internal::GetCapturedStdout();
  return {status, ::testing::internal::GetCapturedStderr()};
}

// ---- Tests
// ----------------------------------------------------------------------------------------

TEST(Composition, UnknownDeploymentIsOneLineConfigErrorAtItsKey) {
  const fs::path dir = scratch_dir();
  const std::string file = write(dir / "moon.yaml", "base: " + kSimYaml + "\n\ndeployment: moon\n");
  const CliResult r = run_cli({"--config", file}, standard_deployments());
  EXPECT_EQ(r.status, common::kExitUsage);
  EXPECT_EQ(r.err, file + ":3: deployment: expected one of hil, lab, sim, got moon\n");
  // lab is registered, so a lab config without its section fails at the section's required keys.
  const std::string lab = write(dir / "lab.yaml", "base: " + kSimYaml + "\ndeployment: lab\n");
  EXPECT_EQ(run_cli({"--check-config", lab}, standard_deployments()).status, common::kExitUsage);
}

TEST(Composition, RegistryPicksTheBackendAndItsSectionIsValidated) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  EXPECT_EQ(registry.names(), (std::vector<std::string>{"hil", "lab", "rig", "sim"}));
  const fs::path dir = scratch_dir();
  // The sim section inherited from sim.yaml may stay; only the chosen deployment's is read.
  const std::string file = write(
      dir / "rig.yaml", "base: " + kSimYaml + "\ndeployment: rig\nrig:\n  fail_at: sometimes\n");
  const CliResult r = run_cli({"--check-config", file}, registry);
  EXPECT_EQ(r.status, common::kExitUsage);
  EXPECT_EQ(r.err, file +
                       ":4: rig.fail_at: expected one of configure, consumers, period, activate, "
                       "never, got sometimes\n");
  EXPECT_THROW(
      {
        cfg::DeploymentRegistry twice = registry_with_rig();
        twice.add(sim::deployment_entry());
      },
      std::invalid_argument);
}

TEST(Composition, LifecycleFailureIsOneLineNamingTheBackendAndExitsTwo) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  const fs::path dir = scratch_dir();
  // consumers: the backend's telemetry consumers are opened in the configure step.
  for (const std::string step : {"configure", "consumers", "activate"}) {
    SCOPED_TRACE(step);
    g_rig = {};
    const std::string file =
        write(dir / "rig.yaml",
              "base: " + kSimYaml + "\ndeployment: rig\nrig: {fail_at: " + step + "}\n");
    const CliResult r = run_cli({"--config", file, "--quiet"}, registry);
    EXPECT_EQ(r.status, common::kExitFault);
    const std::string expected =
        step == "configure"
            ? "juggler: rig: configure failed: no controller answers at 192.0.2.1:30200 (timed "
              "out after 1 s)\n"
        : step == "consumers"
            ? "juggler: rig: configure failed: dds_create_writer (state): Error\n"
            : "juggler: rig: activate failed: the controller refused commanding\n";
    EXPECT_EQ(r.err, expected);
    EXPECT_EQ(g_rig.activated, 0);
    EXPECT_GE(g_rig.deactivated, 1);  // what was brought up is brought down
  }
}

// The rig's lifecycle calls since g_rig was reset: configure, activate, deactivate.
std::vector<int> rig_calls() { return {g_rig.configured, g_rig.activated, g_rig.deactivated}; }

TEST(Composition, EveryFailureAfterConfigureDeactivatesWhatWasConfigured) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  const fs::path dir = scratch_dir();
  // The arm reports no send period: refused after configure.
  g_rig = {};
  const std::string no_period = write(
      dir / "period.yaml", "base: " + kSimYaml + "\ndeployment: rig\nrig: {fail_at: period}\n");
  const CliResult r = run_cli({"--config", no_period, "--quiet"}, registry);
  EXPECT_EQ(r.status, common::kExitFault);
  EXPECT_EQ(r.err, "juggler: rig: configure failed: the arm reports no send period\n");
  EXPECT_EQ(rig_calls(), (std::vector<int>{1, 0, 1}));
  // The telemetry log cannot be opened (its directory would be inside a file): after configure.
  g_rig = {};
  const std::string file = write(dir / "rig.yaml", "base: " + kSimYaml + "\ndeployment: rig\n");
  const std::string not_a_dir = write(dir / "plain-file", "x");
  const CliResult logged =
      run_cli({"--config", file, "--quiet", "--log", not_a_dir + "/log"}, registry);
  EXPECT_EQ(logged.status, common::kExitFault);
  EXPECT_NE(logged.err.find("cannot create log directory"), std::string::npos) << logged.err;
  EXPECT_EQ(rig_calls(), (std::vector<int>{1, 0, 1}));
  // An orderly run deactivates once, not again on the way out.
  g_rig = {};
  EXPECT_EQ(run_cli({"--config", file, "--quiet", "--duration", "0.2"}, registry).status,
            common::kExitOk);
  EXPECT_EQ(rig_calls(), (std::vector<int>{1, 1, 1}));
}

TEST(Realtime, EachRefusalIsOneLineSayingHowToGrantIt) {
  const std::string fifo = platform::fifo_refusal(90, EPERM);
  EXPECT_EQ(
      fifo.rfind("cannot set SCHED_FIFO priority 90: Operation not permitted (CAP_SYS_NICE ", 0),
      0U)
      << fifo;
  for (const char* how : {"RLIMIT_RTPRIO", "realtime.mode: off"}) {
    EXPECT_NE(fifo.find(how), std::string::npos) << how << ": " << fifo;
  }
  const std::string memlock = platform::memlock_refusal(ENOMEM);
  EXPECT_EQ(
      memlock.rfind("cannot lock memory (mlockall): Cannot allocate memory (CAP_IPC_LOCK ", 0), 0U)
      << memlock;
  for (const char* how : {"RLIMIT_MEMLOCK", "ulimit -l unlimited", "LimitMEMLOCK=infinity",
                          "setcap cap_ipc_lock+ep", "realtime.lock_memory: false"}) {
    EXPECT_NE(memlock.find(how), std::string::npos) << how << ": " << memlock;
  }
  for (const std::string& line : {fifo, memlock, platform::pin_refusal(4000, EINVAL)}) {
    EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  }
}

TEST(Composition, TheFlightRecorderDumpsTheEndsStopIntoTheLogDirectory) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  const fs::path dir = scratch_dir();
  g_rig = {};
  const std::string file =
      write(dir / "rig.yaml", "base: " + kSimYaml + "\ndeployment: rig\nrecorder: {cycles: 50}\n");
  const cfg::Config config = cfg::load_config(file, {}, registry);
  RunOptions options;
  options.duration_s = 0.3;
  options.progress = false;
  options.log_dir = (dir / "log").string();
  const RunResult r = run(config, registry, options);
  // A real-time arm's orderly end brakes, holds and reaches STOP: one dump, named.
  const fs::path dump = dir / "log" / "flight-recorder-1-stop.csv";
  EXPECT_EQ(r.summary.names.at("flight_recorder_file"), dump.string());
  EXPECT_EQ(r.summary.extra.at("flight_recorder_dumps"), 1.0);
  EXPECT_EQ(r.summary.extra.at("flight_recorder_cycles"), 50.0);
  EXPECT_EQ(r.summary.rt_heap_allocations, 0U);
  EXPECT_EQ(r.summary.names.at("realtime_policy"), "SCHED_OTHER");  // realtime.mode off
  EXPECT_EQ(r.summary.names.at("realtime_mode"), "off");
  std::ifstream in(dump);
  std::string header, line, last;
  std::getline(in, header);
  int rows = 0;
  while (std::getline(in, line)) {
    last = line;
    ++rows;
  }
  EXPECT_EQ(rows, 50);
  EXPECT_NE(last.find(",STOP,"), std::string::npos) << last;
  // Summarised in JSON, read back as it was written.
  const Summary back = summary_from_json(to_json(r.summary));
  EXPECT_EQ(back.names.at("flight_recorder_file"), dump.string());
  EXPECT_EQ(back.names.at("realtime_policy"), "SCHED_OTHER");
}

TEST(Composition, WithoutGroundTruthTheRunIsScoredFromTheEstimate) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  const fs::path dir = scratch_dir();
  g_rig = {};
  const std::string file = write(dir / "rig.yaml", "base: " + kSimYaml + "\ndeployment: rig\n");
  const cfg::Config config = cfg::load_config(file, {}, registry);
  RunOptions options;
  options.duration_s = 3.0;
  options.progress = false;
  options.log_dir = (dir / "log").string();
  const RunResult r = run(config, registry, options);
  EXPECT_EQ(g_rig.configured, 1);
  EXPECT_EQ(g_rig.activated, 1);
  EXPECT_EQ(g_rig.deactivated, 1);
  EXPECT_EQ(r.summary.deployment, "rig");
  EXPECT_FALSE(r.summary.scored_from_truth);
  EXPECT_NE(to_text(r.summary).find("scored from the estimate"), std::string::npos);
  EXPECT_NE(to_json(r.summary).find("\"scored_from\": \"estimate\""), std::string::npos);
  EXPECT_NEAR(r.summary.sim_time_s, 3.0, 0.002);      // the run's length is the HAL clock's
  EXPECT_GT(r.summary.hits, 0U);                      // the estimator's impacts
  EXPECT_EQ(r.summary.extra.at("rig_figure"), 42.0);  // the backend's own statistics
  EXPECT_EQ(r.summary.extra.at("telemetry_dropped"), 0.0);
  // The CSV has no true ball: those columns are nan.
  std::ifstream csv(dir / "log" / "telemetry.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  EXPECT_NE(row.find(",nan,nan,nan,"), std::string::npos) << row;
}

TEST(Composition, HoldAndHomeRunInSimulationWithoutABallVerdict) {
  const cfg::DeploymentRegistry registry = standard_deployments();
  RunOptions options;
  options.duration_s = 2.0;
  options.progress = false;
  const cfg::Config hold = cfg::load_config(kSimYaml, {"control.mode=hold"}, registry);
  const RunResult h = run(hold, registry, options);
  EXPECT_EQ(h.exit_status, common::kExitOk);
  EXPECT_EQ(h.summary.run_mode, "hold");
  EXPECT_EQ(h.summary.operation_mode, "AUT");
  EXPECT_EQ(h.summary.final_mode, "STANDING");
  EXPECT_EQ(h.summary.end_reason, EndReason::kNone);
  EXPECT_FALSE(h.summary.dropped);
  EXPECT_NEAR(h.summary.sim_time_s, 2.0, 0.002);  // the ball fell: no verdict ended the run
  EXPECT_EQ(h.summary.rt_heap_allocations, 0U);
  EXPECT_NE(to_text(h.summary).find("Held still after"), std::string::npos);
  // The simulated arm starts at home: home ends once settled there, well before the duration.
  const cfg::Config home = cfg::load_config(kSimYaml, {"control.mode=home"}, registry);
  const RunResult m = run(home, registry, options);
  EXPECT_EQ(m.exit_status, common::kExitOk);
  EXPECT_EQ(m.summary.run_mode, "home");
  EXPECT_EQ(m.summary.extra.at("home_reached"), 1.0);
  EXPECT_LT(m.summary.sim_time_s, 1.0);
  EXPECT_NE(to_json(m.summary).find("\"run_mode\": \"home\""), std::string::npos);
}

TEST(Composition, AHomeThatDoesNotSettleInTimeIsAVerdict) {
  const cfg::DeploymentRegistry registry = standard_deployments();
  RunOptions options;
  options.duration_s = 1.0;
  options.progress = false;
  const cfg::Config config =
      cfg::load_config(kSimYaml, {"control.mode=home", "control.home_settle_s=5"}, registry);
  const RunResult r = run(config, registry, options);
  EXPECT_EQ(r.exit_status, common::kExitDropped);
  EXPECT_EQ(r.summary.end_reason, EndReason::kHomeNotReached);
  EXPECT_EQ(r.summary.extra.at("home_reached"), 0.0);
  EXPECT_NE(to_text(r.summary).find("HOME NOT REACHED"), std::string::npos);
}

// Issue 19, reach: a start predicted to land beyond the paddle rim's reach from the base axis
// (from the model) is refused, the arm left at home, and ends as `unreachable`, not `dropped`;
// one between the centre's reach and the rim's is met off-centre and juggled.
std::string start_at(double r_m) {
  return "sim.ball.start_position=[" + std::to_string(r_m) + ",0.0,1.0]";
}

TEST(Composition, AStartBeyondTheRimsReachIsRefusedAsUnreachable) {
  const cfg::DeploymentRegistry registry = standard_deployments();
  RunOptions options;
  options.duration_s = 3.0;
  options.progress = false;
  const core::PaddleReach reach =
      core::paddle_reach(cfg::load_config(kSimYaml, {}, registry).robot);
  const cfg::Config config = cfg::load_config(kSimYaml, {start_at(reach.rim_m() + 0.05)}, registry);
  const RunResult r = run(config, registry, options);
  EXPECT_EQ(r.exit_status, common::kExitDropped);
  EXPECT_EQ(r.summary.end_reason, EndReason::kUnreachable);
  EXPECT_EQ(r.summary.hits, 0U);
  EXPECT_LT(r.summary.sim_time_s, 1.0);  // ended when the ball fell past
  EXPECT_EQ(r.summary.extra.at("unreachable_balls"), 1.0);
  EXPECT_NEAR(r.summary.extra.at("reach_rim_m"), reach.rim_m(), 1e-9);
  EXPECT_LT(r.summary.max_joint_velocity_ratio, 1e-6);  // the arm never moved toward it
  EXPECT_NE(to_text(r.summary).find("UNREACHABLE"), std::string::npos);
  EXPECT_NE(to_json(r.summary).find("\"end_reason\": \"unreachable\""), std::string::npos);
  EXPECT_EQ(summary_from_json(to_json(r.summary)).end_reason, EndReason::kUnreachable);
}

TEST(Composition, ARimBandStartIsMetOffCentreAndJuggled) {
  const cfg::DeploymentRegistry registry = standard_deployments();
  RunOptions options;
  options.duration_s = 4.0;
  options.progress = false;
  const core::PaddleReach reach =
      core::paddle_reach(cfg::load_config(kSimYaml, {}, registry).robot);
  const cfg::Config config =
      cfg::load_config(kSimYaml, {start_at(reach.centre_m() + 0.04)}, registry);
  const RunResult r = run(config, registry, options);
  EXPECT_EQ(r.exit_status, common::kExitOk);
  EXPECT_EQ(r.summary.end_reason, EndReason::kNone);
  EXPECT_GE(r.summary.hits, 5U);
  EXPECT_GT(r.summary.extra.at("rim_intercept_cycles"), 0.0);
  EXPECT_EQ(r.summary.limit_violations, 0U);
}

TEST(Composition, RealtimeTryWarnsAndRunsEnforceRefusesWithOneLine) {
  const cfg::DeploymentRegistry registry = registry_with_rig();
  const fs::path dir = scratch_dir();
  const std::string base = "base: " + kSimYaml + "\ndeployment: rig\n";
  // try: what the machine does not allow is a warning, one line each, and the run goes on.
  const std::string try_file = write(
      dir / "try.yaml", base + "realtime: {mode: try, priority: 1, cpu: 0, lock_memory: false}\n");
  const CliResult tried = run_cli({"--config", try_file, "--quiet", "--duration", "0.2"}, registry);
  EXPECT_EQ(tried.status, common::kExitOk) << tried.err;
  std::istringstream lines(tried.err);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("juggler: controller operation mode ", 0) == 0) continue;  // the log's line
    EXPECT_EQ(line.rfind("juggler: realtime: cannot ", 0), 0U) << line;
  }
  int policy = 0;
  sched_param param{};
  (void)pthread_getschedparam(pthread_self(), &policy, &param);
  EXPECT_EQ(policy, SCHED_OTHER);  // restored after the run
  // enforce: a setting that cannot be applied stops the program before anything moves (a CPU this
  // machine does not have fails for every user, privileged or not).
  g_rig = {};
  const std::string enforce_file = write(
      dir / "enforce.yaml", base + "realtime: {mode: enforce, cpu: 1023, lock_memory: false}\n");
  const CliResult refused = run_cli({"--config", enforce_file, "--quiet"}, registry);
  EXPECT_EQ(refused.status, common::kExitFault);
  // One line, saying how to grant what is missing (docs/deployment.md, "Real-time set-up").
  EXPECT_EQ(refused.err.rfind(
                "juggler: realtime: cannot pin the loop thread to CPU 1023: Invalid argument "
                "(CPUs on-line ",
                0),
            0U)
      << refused.err;
  EXPECT_NE(refused.err.find("; set realtime.cpu to an on-line CPU this process's cpuset "
                             "allows, or allow CPU 1023 (taskset -c, CPUAffinity= in the systemd "
                             "unit, the cgroup's cpuset.cpus)\n"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1);
  EXPECT_EQ(g_rig.configured, 1);
  EXPECT_EQ(g_rig.activated, 0);
  EXPECT_GE(g_rig.deactivated, 1);
  (void)pthread_getschedparam(pthread_self(), &policy, &param);
  EXPECT_EQ(policy, SCHED_OTHER);
}

// Counts rows on the drain thread and checks they are every cycle, in order.
class CycleCounter final : public hal::TelemetryConsumer {
 public:
  void consume(const hal::TelemetryRow& row) override {
    if (rows > 0 && row.cycle.seq != last_seq + 1) ++gaps;
    if (!row.has_truth || row.truth.stamp_ns != row.cycle.stamp_ns) ++without_truth;
    last_seq = row.cycle.seq;
    ++rows;
  }
  void finish() override { finished = true; }
  std::uint64_t rows = 0, gaps = 0, without_truth = 0;
  std::uint32_t last_seq = 0;
  bool finished = false;
};

TEST(Composition, TelemetrySinkReceivesEveryCycleInSimulation) {
  const cfg::DeploymentRegistry registry = standard_deployments();
  const cfg::Config config = cfg::load_config(kSimYaml, {}, registry);
  CycleCounter counter;
  RunOptions options;
  options.duration_s = 2.0;
  options.progress = false;
  options.telemetry = {&counter};
  const RunResult r = run(config, registry, options);
  EXPECT_TRUE(counter.finished);
  EXPECT_EQ(counter.rows, 2001U);  // the state at t = 0 and one per 1 ms period up to 2 s
  EXPECT_EQ(static_cast<double>(counter.rows), r.summary.extra.at("telemetry_recorded"));
  EXPECT_EQ(counter.gaps, 0U);
  EXPECT_EQ(counter.without_truth, 0U);  // each row carries the plant's truth at its state
  EXPECT_EQ(r.summary.extra.at("telemetry_dropped"), 0.0);
}

// The pipeline alone, with a consumer held up on its first row.
class HeldConsumer final : public hal::TelemetryConsumer {
 public:
  void consume(const hal::TelemetryRow& row) override {
    if (rows++ == 0) {
      first_seen.store(true);
      while (!release.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (row.cycle.seq != expected_seq++) ++out_of_order;
  }
  std::atomic<bool> first_seen{false}, release{false};
  std::uint64_t rows = 0, out_of_order = 0;
  std::uint32_t expected_seq = 0;
};

TEST(TelemetryPipeline, LosslessWaitsForRoomAndLosesNothing) {
  constexpr std::size_t kRows = TelemetryPipeline::kCapacity + 500;
  TelemetryPipeline pipeline(nullptr, TelemetryMode::kLossless);
  HeldConsumer consumer;
  pipeline.add(consumer);
  pipeline.start();
  std::atomic<std::size_t> pushed{0};
  std::thread loop([&] {
    hal::CycleRecord rec{};
    for (std::size_t i = 0; i < kRows; ++i) {
      rec.seq = static_cast<std::uint32_t>(i);
      pipeline.record(rec);
      pushed.store(i + 1);
    }
  });
  while (!consumer.first_seen.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // The consumer holds row 0: the ring fills and the producer waits at row 1 + capacity.
  for (int i = 0; i < 20000 && pushed.load() < 1 + TelemetryPipeline::kCapacity; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(pushed.load(), 1 + TelemetryPipeline::kCapacity);
  consumer.release.store(true);
  loop.join();
  pipeline.stop();
  EXPECT_EQ(consumer.rows, kRows);
  EXPECT_EQ(consumer.out_of_order, 0U);
  EXPECT_EQ(pipeline.dropped(), 0U);
}

TEST(TelemetryPipeline, RealTimeModeNeverWaitsAndCountsDrops) {
  constexpr std::size_t kRows = TelemetryPipeline::kCapacity + 500;
  TelemetryPipeline pipeline(nullptr, TelemetryMode::kDropWhenFull);
  HeldConsumer consumer;
  pipeline.add(consumer);
  pipeline.start();
  hal::CycleRecord rec{};
  pipeline.record(rec);  // row 0, which the consumer holds
  while (!consumer.first_seen.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  for (std::size_t i = 1; i < kRows; ++i) {
    rec.seq = static_cast<std::uint32_t>(i);
    pipeline.record(rec);  // returns at once even though nothing drains
  }
  EXPECT_EQ(pipeline.dropped(), kRows - 1 - TelemetryPipeline::kCapacity);
  consumer.release.store(true);
  pipeline.stop();
  EXPECT_EQ(consumer.rows, 1 + TelemetryPipeline::kCapacity);
  EXPECT_EQ(pipeline.recorded(), kRows);
}

// A real arm's first state may be older than the loop's start (the FRI client waits for it in
// activate()): the run then starts at that state, so t_s is never negative; later rows keep it.
TEST(TelemetryPipeline, TheRunStartsNoLaterThanTheFirstRowsState) {
  class Starts final : public hal::TelemetryConsumer {
   public:
    void consume(const hal::TelemetryRow& row) override { starts.push_back(row.run_start_ns); }
    std::vector<hal::Nanos> starts;
  } consumer;
  TelemetryPipeline pipeline(nullptr, TelemetryMode::kDropWhenFull);
  pipeline.add(consumer);
  pipeline.start();
  pipeline.set_run_start(1'000'000);
  hal::CycleRecord rec{};
  for (const hal::Nanos stamp : {999'700, 1'000'700, 999'000}) {
    rec.stamp_ns = stamp;
    pipeline.record(rec);
  }
  EXPECT_EQ(pipeline.run_start(), 999'700);
  pipeline.stop();
  EXPECT_EQ(consumer.starts, (std::vector<hal::Nanos>{999'700, 999'700, 999'700}));
  // A first state after the start leaves it.
  TelemetryPipeline later(nullptr, TelemetryMode::kDropWhenFull);
  later.set_run_start(1'000'000);
  rec.stamp_ns = 1'000'500;
  later.record(rec);
  EXPECT_EQ(later.run_start(), 1'000'000);
}

}  // namespace
}  // namespace juggler::app
