// Two processes over real loopback UDP (not Cyclone's in-process shortcut): our reader against the
// juggler-dds-ball tool publishing from another process, and the other way round.
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>

#include <string>
#include <vector>

#include "juggler/core/alloc_guard.hpp"
#include "juggler/dds/ball_publisher.hpp"
#include "juggler/dds/ball_source.hpp"
#include "juggler/platform/monotonic_clock.hpp"
#include "support.hpp"

extern char** environ;

namespace juggler::dds {
namespace {

using testing::eventually;
using testing::loopback_params;

pid_t spawn(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  EXPECT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(DdsInterop, ReaderGetsSamplesFromAnotherProcessOnItsOwnClock) {
  DdsParams p = loopback_params("interop_in");
  // This test is about the wire between processes, not staleness: on a loaded machine this
  // process may stall for 100 ms; keep such samples (age limit 2 s, history 512).
  p.check.max_age_ns = 2 * hal::kNanosPerSecond;
  p.reader_depth = 512;
  p.check.tracker_ids.ids[0] = 9;  // the tool publishes as tracker 9
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);  // kEstimate: the tool stamps 77 s ahead of our clock
  source.configure();
  const Nanos started = clock.now();
  const pid_t pid = spawn({JUGGLER_DDS_BALL_TOOL, "pub", "--config", p.config_path, "--topic",
                           p.ball_topic, "--count", "200", "--period-us", "2000", "--tracker", "9",
                           "--clock-offset-s", "77", "--timeout-s", "20"});
  ASSERT_GT(pid, 0);
  std::vector<hal::BallObservation> got;
  hal::BallObservation buf[16];
  int exit_code = -1;
  auto drain = [&] {
    const int n = source.poll(buf);
    EXPECT_GE(n, 0);
    for (int i = 0; i < n; ++i) {
      got.push_back(buf[i]);
      EXPECT_LE(buf[i].capture_stamp_ns, clock.now());
      EXPECT_GE(buf[i].capture_stamp_ns, started);  // mapped back from 77 s ahead
    }
  };
  // Until the publisher has finished (it exits ~100 ms after its last sample).
  ASSERT_TRUE(eventually(
      [&] {
        drain();
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) != pid) return false;
        exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        return true;
      },
      30.0));
  drain();
  EXPECT_EQ(exit_code, 0);
  // Best effort over loopback: allow a few losses on a loaded machine, never disorder.
  // Some held back while the clock locks (8 distinct receptions; more samples when this process
  // was slow and took them in batches) or after a clock step; a few lost at most.
  const SampleCounters& c = source.counters();
  EXPECT_EQ(got.size(), c.count(Verdict::kAccepted));
  EXPECT_GE(
      c.count(Verdict::kAccepted) + c.count(Verdict::kClockSync) + c.count(Verdict::kClockStep),
      190u);
  EXPECT_GE(got.size(), 100u);
  EXPECT_GE(c.count(Verdict::kClockSync), 8u);
  for (std::size_t i = 1; i < got.size(); ++i) {
    EXPECT_GT(got[i].seq, got[i - 1].seq);
    EXPECT_GT(got[i].capture_stamp_ns, got[i - 1].capture_stamp_ns);
  }
  EXPECT_EQ(source.counters().rejected(), 0u);
  ASSERT_NE(source.filter().track(9), nullptr);
  // The tool is gone, and discovery says so (its participant's goodbye travels reliably).
  EXPECT_TRUE(eventually([&] { return source.matched_writers() == 0; }, 10.0));
}

// Samples from another process arrive as serialised data in Cyclone's receive thread; taking them
// returns their buffers to Cyclone's pool from the taking thread. Counted over every poll.
TEST(DdsInterop, PollOfSamplesFromAnotherProcessAllocatesNothing) {
  ASSERT_TRUE(core::alloc::self_test());
  DdsParams p = loopback_params("interop_alloc");
  p.check.max_age_ns = 2 * hal::kNanosPerSecond;
  p.reader_depth = 512;
  p.check.tracker_ids.ids[0] = 9;
  platform::MonotonicClock clock;
  DdsBallSource source(p, clock);
  source.configure();
  const pid_t pid =
      spawn({JUGGLER_DDS_BALL_TOOL, "pub", "--config", p.config_path, "--topic", p.ball_topic,
             "--count", "1500", "--period-us", "1000", "--tracker", "9", "--timeout-s", "20"});
  ASSERT_GT(pid, 0);
  hal::BallObservation buf[16];
  std::uint64_t allocations = 0;
  std::size_t taken = 0;
  ASSERT_TRUE(eventually(
      [&] {
        const std::uint64_t before = core::alloc::count();
        int n;
        {
          core::alloc::Scope scope;
          n = source.poll(buf);
        }
        // Before the fix, one 2056-byte magazine of Cyclone's serdata pool at the 258th sample
        // taken, and one more when the publisher went away.
        allocations += core::alloc::count() - before;
        taken += static_cast<std::size_t>(n > 0 ? n : 0);
        int status = 0;
        return waitpid(pid, &status, WNOHANG) == pid;
      },
      30.0));
  EXPECT_GE(taken, 1000u);
  EXPECT_EQ(allocations, 0u);
}

TEST(DdsInterop, PublisherReachesAReaderInAnotherProcess) {
  DdsParams p = loopback_params("interop_out");
  const pid_t pid = spawn({JUGGLER_DDS_BALL_TOOL, "sub", "--config", p.config_path, "--topic",
                           p.ball_topic, "--expect", "280", "--timeout-s", "30"});
  ASSERT_GT(pid, 0);
  DdsBallPublisher publisher(p);
  publisher.configure();
  ASSERT_TRUE(eventually([&] { return publisher.matched_readers() >= 1; }, 20.0));
  // Matched here does not yet mean matched there (best effort drops what the reader cannot place).
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  platform::MonotonicClock clock;
  // More than the reader expects, paced, so a few losses, or samples held back while its clock
  // re-locks after a stall on a loaded machine, do not matter.
  for (std::uint32_t k = 0; k < 330; ++k) {
    ASSERT_TRUE(publisher.publish(RawBallSample{0, clock.now(), k, {0.9, 0.0, 1.0}, 0.002f}));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(wait_exit(pid), 0);
}

}  // namespace
}  // namespace juggler::dds
