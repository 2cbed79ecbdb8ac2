// CMA-ES (app/cmaes.hpp) on functions with a known minimum: it converges within a budget, keeps
// every point inside the unit box, and is a function of its seed.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "juggler/tune/cmaes.hpp"

namespace juggler::app {
namespace {

double shifted_sphere(const Eigen::VectorXd& x, const Eigen::VectorXd& centre) {
  return (x - centre).squaredNorm();
}

// Rosenbrock's valley with its minimum (1, 1) moved to (0.7, 0.6) and shrunk into the box.
double rosenbrock(const Eigen::VectorXd& u) {
  const double x = 4.0 * (u[0] - 0.7) + 1.0, y = 4.0 * (u[1] - 0.6) + 1.0;
  return 100.0 * (y - x * x) * (y - x * x) + (1.0 - x) * (1.0 - x);
}

template <class F>
int minimise(tune::Cmaes& es, F&& f, int max_evaluations, double target) {
  int evaluations = 0;
  while (evaluations < max_evaluations && es.best_cost() > target) {
    std::vector<double> costs;
    for (const Eigen::VectorXd& x : es.ask()) costs.push_back(f(x));
    evaluations += static_cast<int>(costs.size());
    es.tell(costs);
  }
  return evaluations;
}

TEST(Cmaes, ConvergesOnAShiftedSphereWithinTheBudget) {
  Eigen::VectorXd centre(6);
  centre << 0.8, 0.2, 0.65, 0.3, 0.55, 0.9;
  tune::Cmaes es(Eigen::VectorXd::Constant(6, 0.1), 0.3, 0, 7);
  EXPECT_EQ(es.population(), 9);  // 4 + floor(3 ln 6)
  const int used = minimise(
      es, [&](const Eigen::VectorXd& x) { return shifted_sphere(x, centre); }, 3000, 1e-10);
  EXPECT_LE(es.best_cost(), 1e-10) << "after " << used << " evaluations";
  EXPECT_LT((es.best_x() - centre).norm(), 1e-4);
  EXPECT_LT((es.mean() - centre).norm(), 1e-3);
}

TEST(Cmaes, FollowsRosenbrocksValleyToItsMinimum) {
  tune::Cmaes es(Eigen::Vector2d(0.2, 0.2), 0.2, 0, 3);
  const int used = minimise(es, rosenbrock, 4000, 1e-8);
  EXPECT_LE(es.best_cost(), 1e-8) << "after " << used << " evaluations";
  EXPECT_NEAR(es.best_x()[0], 0.7, 1e-3);
  EXPECT_NEAR(es.best_x()[1], 0.6, 1e-3);
}

TEST(Cmaes, KeepsEveryPointInsideTheBoxAndFindsAMinimumOnItsFace) {
  // The unconstrained minimum (1.4, 0.5, -0.3) lies outside the box: the best point in it is
  // (1, 0.5, 0).
  Eigen::Vector3d centre(1.4, 0.5, -0.3);
  tune::Cmaes es(Eigen::Vector3d::Constant(0.5), 0.5, 12, 11);
  for (int g = 0; g < 120; ++g) {
    std::vector<double> costs;
    for (const Eigen::VectorXd& x : es.ask()) {
      ASSERT_GE(x.minCoeff(), 0.0);
      ASSERT_LE(x.maxCoeff(), 1.0);
      costs.push_back(shifted_sphere(x, centre));
    }
    es.tell(costs);
  }
  EXPECT_NEAR(es.best_x()[0], 1.0, 1e-3);
  EXPECT_NEAR(es.best_x()[1], 0.5, 1e-3);
  EXPECT_NEAR(es.best_x()[2], 0.0, 1e-3);
}

TEST(Cmaes, IsAFunctionOfItsSeed) {
  auto run = [](std::uint64_t seed) {
    tune::Cmaes es(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 6, seed);
    std::vector<double> trace;
    for (int g = 0; g < 15; ++g) {
      std::vector<double> costs;
      for (const Eigen::VectorXd& x : es.ask()) {
        costs.push_back(shifted_sphere(x, Eigen::Vector3d(0.5, 0.5, 0.5)));
        trace.insert(trace.end(), x.data(), x.data() + x.size());
      }
      es.tell(costs);
    }
    return trace;
  };
  EXPECT_EQ(run(42), run(42));  // bit for bit
  EXPECT_NE(run(42), run(43));
}

TEST(Cmaes, RefusesAMismatchedOrNonFiniteTell) {
  tune::Cmaes es(Eigen::Vector2d(0.5, 0.5), 0.3, 4, 1);
  (void)es.ask();
  EXPECT_THROW(es.tell({1.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(es.tell({1.0, 2.0, NAN, 3.0}), std::invalid_argument);
  EXPECT_THROW(tune::Cmaes(Eigen::VectorXd(0), 0.3, 4, 1), std::invalid_argument);
}

// A tune resumed after an interruption continues from the state it wrote (README "Tuning the
// gains"): restored into a fresh object, the search asks the same points bit for bit. The odd
// population (3 x 5 normals a generation) leaves a Box-Muller spare in every other state.
TEST(Cmaes, ContinuesBitForBitFromItsSavedState) {
  const Eigen::Vector3d centre(0.7, 0.2, 0.4);
  auto generations = [&](tune::Cmaes& es, int count, std::vector<double>& trace) {
    for (int g = 0; g < count; ++g) {
      std::vector<double> costs;
      for (const Eigen::VectorXd& x : es.ask()) {
        costs.push_back(shifted_sphere(x, centre));
        trace.insert(trace.end(), x.data(), x.data() + x.size());
      }
      es.tell(costs);
    }
  };
  std::vector<double> whole, resumed;
  tune::Cmaes uninterrupted(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 5, 9);
  generations(uninterrupted, 20, whole);
  for (int stop_after : {7, 8}) {
    resumed.clear();
    tune::Cmaes first(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 5, 9);
    generations(first, stop_after, resumed);
    const std::string saved = first.state();
    tune::Cmaes second(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 5, 9);
    second.restore(saved);
    EXPECT_EQ(second.state(), saved);
    generations(second, 20 - stop_after, resumed);
    EXPECT_EQ(resumed, whole) << "stopped after " << stop_after;  // bit for bit
    EXPECT_EQ(second.state(), uninterrupted.state());
    EXPECT_EQ(second.generation(), 20);
  }
}

TEST(Cmaes, RefusesAStateThatDoesNotFit) {
  tune::Cmaes es(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 5, 9);
  (void)es.ask();
  EXPECT_THROW((void)es.state(), std::logic_error);  // between ask and tell
  es.tell({1.0, 2.0, 3.0, 4.0, 5.0});
  const std::string saved = es.state();
  tune::Cmaes other_dimension(Eigen::Vector2d(0.3, 0.6), 0.3, 5, 9);
  EXPECT_THROW(other_dimension.restore(saved), std::invalid_argument);
  tune::Cmaes other_population(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 6, 9);
  EXPECT_THROW(other_population.restore(saved), std::invalid_argument);
  tune::Cmaes same(Eigen::Vector3d(0.3, 0.6, 0.5), 0.3, 5, 9);
  const std::string before = same.state();
  EXPECT_THROW(same.restore(saved.substr(0, saved.find("cmaes.rng="))), std::invalid_argument);
  std::string bad = saved;
  bad.replace(bad.find("cmaes.sigma=") + 12, 2, "zz");
  EXPECT_THROW(same.restore(bad), std::invalid_argument);
  EXPECT_EQ(same.state(), before);  // unchanged by a refused restore
}

}  // namespace
}  // namespace juggler::app
