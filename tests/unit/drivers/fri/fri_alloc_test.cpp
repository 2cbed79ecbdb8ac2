// The client's and the server's per-cycle paths allocate nothing (the heap counter from rt_core).
// A separate executable: the counter interposes malloc (or, under ASan/TSan, the sanitizer hooks).
#include <gtest/gtest.h>

#include "juggler/core/alloc_guard.hpp"
#include "lockstep.hpp"

namespace juggler::fri {
namespace {

using testing::LockStep;

TEST_F(LockStep, ClientAndServerAllocateNothingPerCycle) {
  namespace alloc = core::alloc;
  ASSERT_TRUE(alloc::hooked());
  ASSERT_TRUE(alloc::self_test());
  ASSERT_GT(run_until(Session::kCommandingActive, 200), 0);
  int ok = 0;
  const std::uint64_t before = alloc::count();
  {
    alloc::Scope scope;
    for (int k = 0; k < 500; ++k) {
      server->poll_answers();
      RobotSnapshot snap;
      snap.q = server->commanded_position();
      snap.stamp_ns = static_cast<hal::Nanos>(++ticks) * 2'000'000;  // the robot's clock advances
      if (server->send_monitor(snap) != hal::Status::kOk) continue;
      hal::ArmState s{};
      if (client->await_state(s, clock.now() + hal::kNanosPerSecond) != hal::Status::kOk) continue;
      hal::ArmCommand cmd{s.seq, s.q_commanded_rad};
      cmd.q_rad.v[6] += 1e-6;
      if (client->send(cmd) == hal::Status::kOk) ++ok;
    }
    server->poll_answers();
  }
  EXPECT_EQ(alloc::count() - before, 0u);
  EXPECT_EQ(ok, 500);
  EXPECT_EQ(server->session(), Session::kCommandingActive);
}

}  // namespace
}  // namespace juggler::fri
