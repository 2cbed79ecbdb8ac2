// One full core step, and its parts, on the default iiwa 7 set-up, while juggling.
// Run: build/release/bin/core_step_bench --benchmark_repetitions=10
// --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "fake_hal.hpp"
#include "juggler/core/executive.hpp"
#include "shipped_model.hpp"  // tests/support

namespace juggler::core {
namespace {

RobotModel iiwa7() { return testing::shipped_model("iiwa7"); }

// The executive in JUGGLING: a ball bouncing on a plane through the paddle's home height, the arm
// following the commands exactly. Each benchmark iteration is one cycle; only `compute` is timed.
void BM_CoreStep(benchmark::State& st) {
  const RobotModel model = iiwa7();
  testing::FakeClock clock;
  testing::FakeArm arm(clock, 1'000'000, hal::Vec7::from(model.q_home_rad));
  testing::FakeBall ball(clock, 0.9, 0.03, 1.0, 0.22);
  ExecutiveParams params;
  Executive exec(model, params, arm, ball, clock, nullptr);
  exec.activate();
  for (int k = 0; k < 500; ++k) (void)exec.cycle();
  if (exec.mode() != Mode::kJuggling) st.SkipWithError("executive did not reach JUGGLING");
  std::array<hal::BallObservation, 8> obs{};
  hal::ArmState state{};
  for (auto _ : st) {
    (void)arm.await_state(state, 0);
    const int n = ball.poll(obs);
    const auto t0 = std::chrono::steady_clock::now();
    hal::ArmCommand cmd{};
    const bool have = exec.compute(
        state, std::span<const hal::BallObservation>(obs.data(), static_cast<std::size_t>(n)), cmd);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(cmd);
    if (have) (void)arm.send(cmd);
    st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
  }
  st.counters["juggling"] = exec.mode() == Mode::kJuggling ? 1.0 : 0.0;
}
BENCHMARK(BM_CoreStep)->UseManualTime()->Iterations(20000);

void BM_Kinematics(benchmark::State& st) {
  const RobotModel model = iiwa7();
  const Kinematics kin(model);
  PaddleKinematics pk;
  Vec7 q = model.q_home_rad;
  for (auto _ : st) {
    q[0] += 1e-6;
    kin.paddle(q, pk);
    benchmark::DoNotOptimize(pk);
  }
}
BENCHMARK(BM_Kinematics);

PaddleKinematics paddle_at_home(const RobotModel& model) {
  PaddleKinematics pk;
  Kinematics(model).paddle(model.q_home_rad, pk);
  return pk;
}

void BM_IkSolve(benchmark::State& st) {
  const RobotModel model = iiwa7();
  const DifferentialIk ik(model, IkParams{});
  const PaddleKinematics pk = paddle_at_home(model);
  Vec5 task;
  task << 0.1, -0.1, 1.0, 0.2, -0.1;
  for (auto _ : st) {
    task[0] += 1e-9;
    benchmark::DoNotOptimize(ik.solve(task, pk.J, model.q_home_rad));
  }
}
BENCHMARK(BM_IkSolve);

// The saturation step (docs/tuning.md) beside the solve it follows: inside the box (one check),
// and with a box that holds `st.range(0)` joints at a fifth of the solve's speed (one 5x5
// solve per held joint).
void BM_IkSaturate(benchmark::State& st) {
  const RobotModel model = iiwa7();
  const DifferentialIk ik(model, IkParams{});
  const PaddleKinematics pk = paddle_at_home(model);
  Vec5 task;
  task << -0.6, 0.1, -0.4, 0.0, 0.0;
  const Vec7 qd = ik.solve(task, pk.J, model.q_home_rad);
  Vec7 lo = Vec7::Constant(-10.0), hi = Vec7::Constant(10.0);
  // The joints the solve moves most, held first.
  std::array<int, kJoints> order{0, 1, 2, 3, 4, 5, 6};
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return std::abs(qd[a]) > std::abs(qd[b]); });
  for (int k = 0; k < st.range(0); ++k) {
    const int j = order[static_cast<std::size_t>(k)];
    (qd[j] > 0 ? hi : lo)[j] = 0.2 * qd[j];
  }
  Vec7 in = qd;
  for (auto _ : st) {
    in[6] += 1e-12;
    benchmark::DoNotOptimize(ik.saturate(in, pk.J, lo, hi));
  }
}
BENCHMARK(BM_IkSaturate)->Arg(0)->Arg(1)->Arg(3);

void BM_Law(benchmark::State& st) {
  LawParams p;
  LawInput in{{0.9, 0.02, 0.8}, {0.05, 0.0, -2.0}, {0.88, 0.0, 0.2},
              Vec3::UnitZ(),    Vec3::Zero(),      0.2};
  for (auto _ : st) {
    in.ball_position_m.z() += 1e-9;
    benchmark::DoNotOptimize(paddle_twist(p, in, BallModel{}));
  }
}
BENCHMARK(BM_Law);

}  // namespace
}  // namespace juggler::core

BENCHMARK_MAIN();
