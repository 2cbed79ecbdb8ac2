// The control loop allocates nothing after activation: 10,000+ full cycles through juggling,
// ball lost, and the fault path (HOLD, STOP), under a malloc-counting guard.
#include <gtest/gtest.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "fake_hal.hpp"  // tests/support
#include "juggler/core/alloc_guard.hpp"
#include "juggler/core/executive.hpp"
#include "shipped_model.hpp"  // tests/support

#if defined(__SANITIZE_ADDRESS__)
// Under ASan the sanitizer's allocator stands in for the guard's interposers; by default it aborts
// on a bad alignment. Ask it for the POSIX behaviour (EINVAL / nullptr) that the test checks.
extern "C" const char* __asan_default_options() { return "allocator_may_return_null=1"; }
#endif

namespace juggler::core {
namespace {

TEST(AllocGuard, SeesEveryInterposedAllocator) {
  // One probe per entry point: removing any single interposer (or the sanitizer hook) fails here.
  ASSERT_TRUE(alloc::hooked());
  for (std::size_t i = 0; i < alloc::kAllocators; ++i) {
    const auto a = static_cast<alloc::Allocator>(i);
    EXPECT_TRUE(alloc::self_test(a)) << alloc::to_string(a) << " was not counted";
  }
  EXPECT_TRUE(alloc::self_test());
}

TEST(AllocGuard, ExemptScopeCountsApart) {
  const std::uint64_t before = alloc::count();
  const std::uint64_t exempt_before = alloc::exempt_count();
  {
    alloc::Scope scope;
    {
      alloc::Exempt plant;
      std::vector<int> v(100);
      v[1] = 1;
    }
    std::vector<int> w(10);
    w[1] = 1;
  }
  EXPECT_EQ(alloc::count(), before + 1);
  EXPECT_EQ(alloc::exempt_count(), exempt_before + 1);
}

TEST(AllocGuard, AlignedAllocatorsFollowPosixOnABadAlignment) {
  void* p = reinterpret_cast<void*>(0x1);
  void* (*volatile aligned)(std::size_t, std::size_t) = ::aligned_alloc;
  int (*volatile posix)(void**, std::size_t, std::size_t) = ::posix_memalign;
  EXPECT_EQ(posix(&p, 3, 64), EINVAL);                  // not a power of two
  EXPECT_EQ(posix(&p, sizeof(void*) / 2, 64), EINVAL);  // not a multiple of sizeof(void*)
  EXPECT_EQ(p, reinterpret_cast<void*>(0x1));           // left alone on failure
  ASSERT_EQ(posix(&p, 64, 64), 0);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % 64, 0u);
  std::free(p);
  errno = 0;
  EXPECT_EQ(aligned(3, 64), nullptr);
  EXPECT_EQ(errno, EINVAL);
}

TEST(AllocGuard, SeesAnAllocation) {
  ASSERT_TRUE(alloc::hooked());
  EXPECT_TRUE(alloc::self_test());
  const std::uint64_t before = alloc::count();
  {
    alloc::Scope scope;
    std::vector<int> v(100);  // operator new -> malloc
    v[3] = 1;
  }
  EXPECT_GE(alloc::count(), before + 1);
  // Outside a scope nothing is counted.
  const std::uint64_t outside = alloc::count();
  std::vector<int> w(100);
  w[1] = 2;
  EXPECT_EQ(alloc::count(), outside);
}

void expect_no_allocation_over_twelve_thousand_cycles(const ExecutiveParams& params) {
  const RobotModel model = testing::shipped_model("iiwa7");
  testing::FakeClock clock;
  testing::FakeArm arm(clock, 1'000'000, hal::Vec7::from(model.q_home_rad));
  testing::FakeBall ball(clock, 0.9, 0.02, 1.0, 0.25);
  Executive exec(model, params, arm, ball, clock, nullptr);
  exec.activate();

  bool saw_juggling = false, saw_lost = false, saw_hold = false, saw_stop = false;
  const std::uint64_t before = alloc::count();
  {
    alloc::Scope everything;  // the fakes too: the whole loop iteration is counted
    for (int k = 0; k < 12000; ++k) {
      if (k == 4000) ball.visible = false;     // ball lost
      if (k == 6000) ball.visible = true;      // comes back
      if (k == 9000) arm.timeout_next = true;  // a late packet (counted, not a fault yet)
      if (k == 10000) arm.nan_next = true;     // a corrupt state: fault -> HOLD -> STOP
      const CycleOutcome out = exec.cycle();
      saw_juggling |= exec.mode() == Mode::kJuggling;
      saw_lost |= exec.mode() == Mode::kBallLost;
      saw_hold |= exec.mode() == Mode::kHold;
      saw_stop |= exec.mode() == Mode::kStop;
      (void)out;
    }
  }
  EXPECT_EQ(alloc::count() - before, 0u);
  EXPECT_TRUE(saw_juggling);
  EXPECT_TRUE(saw_lost);
  EXPECT_TRUE(saw_hold);
  EXPECT_TRUE(saw_stop);
  EXPECT_EQ(exec.faults().count[static_cast<std::size_t>(Fault::kNonFiniteState)], 1u);
  EXPECT_EQ(exec.timeouts(), 1u);
  EXPECT_TRUE(arm.last.q_rad.map().allFinite());
}

TEST(Executive, AllocatesNothingOverTenThousandCyclesIncludingFaultPaths) {
  expect_no_allocation_over_twelve_thousand_cycles(ExecutiveParams{});
}

TEST(Executive, AllocatesNothingWithTheTiltLever) {
  ExecutiveParams params;
  params.law.tilt_lever = true;
  params.law.tilt_lever_rate_per_mps = {-0.24, -0.24};  // the home posture's at C = 2
  expect_no_allocation_over_twelve_thousand_cycles(params);
}

}  // namespace
}  // namespace juggler::core
