#pragma once
// CMA-ES (covariance matrix adaptation evolution strategy, Hansen's (mu/mu_w, lambda) form with
// rank-one and rank-mu updates and cumulative step-size control), in the unit box [0, 1]^n:
// `juggler tune` maps each gain's bounds onto [0, 1]. Samples outside the box are mirrored back
// into it, and the mirrored point is what the update sees, so every point asked for is inside.
// Seeded and deterministic: the same start, step, population and seed give the same points.
// Not real-time code: allocates.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace juggler::tune {

class Cmaes {
 public:
  /// `x0` the start in [0, 1]^n (clamped into it), `sigma0` the initial step in box units,
  /// `lambda` the population (0: the default 4 + floor(3 ln n)), `seed` the sampler's seed.
  Cmaes(const Eigen::VectorXd& x0, double sigma0, int lambda, std::uint64_t seed);

  /// The next generation's `population()` points, each inside [0, 1]^n.
  [[nodiscard]] const std::vector<Eigen::VectorXd>& ask();
  /// The costs of the points of the last ask() (lower is better), in the same order.
  /// Throws std::invalid_argument on a count mismatch or a non-finite cost.
  void tell(const std::vector<double>& costs);

  [[nodiscard]] int population() const { return lambda_; }
  [[nodiscard]] int generation() const { return generation_; }
  [[nodiscard]] double sigma() const { return sigma_; }
  [[nodiscard]] const Eigen::VectorXd& mean() const { return mean_; }
  /// The best point told so far and its cost (+inf before the first tell).
  [[nodiscard]] const Eigen::VectorXd& best_x() const { return best_x_; }
  [[nodiscard]] double best_cost() const { return best_cost_; }

  /// The whole state between a tell() and the next ask(): generation, mean, step size,
  /// covariance and its eigendecomposition, both evolution paths, the best point and cost, the
  /// generator and the Box-Muller spare, as `NAME=VALUE` lines with every double a hex float
  /// (exact). A Cmaes made with the same arguments and restore()d from it asks and tells exactly
  /// as this one would. Throws std::logic_error between an ask() and its tell().
  [[nodiscard]] std::string state() const;
  /// Takes over a state() text. Throws std::invalid_argument naming what does not fit (another
  /// dimension or population, a missing or malformed line); the object is unchanged then.
  void restore(const std::string& text);

 private:
  double normal();  // N(0, 1) by Box-Muller on the generator's raw bits (portable)
  void decompose();

  int n_;
  int lambda_;
  int mu_;
  Eigen::VectorXd weights_;
  double mu_eff_, c_sigma_, d_sigma_, c_c_, c_1_, c_mu_, chi_n_;
  Eigen::VectorXd mean_;
  double sigma_;
  Eigen::MatrixXd cov_;
  Eigen::MatrixXd basis_;  // eigenvectors of cov_
  Eigen::VectorXd scale_;  // square roots of its eigenvalues
  Eigen::VectorXd p_sigma_, p_c_;
  std::vector<Eigen::VectorXd> points_;
  bool asked_ = false;
  int generation_ = 0;
  Eigen::VectorXd best_x_;
  double best_cost_;
  std::mt19937_64 rng_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace juggler::tune
