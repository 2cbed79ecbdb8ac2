#include "juggler/tune/cmaes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace juggler::tune {
namespace {

// Mirrors v into [0, 1] (a point 0.1 beyond a face lands 0.1 inside it).
double mirror(double v) {
  v = std::fmod(std::abs(v), 2.0);
  return v > 1.0 ? 2.0 - v : v;
}

std::string hex(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

template <class M>
std::string hex_all(const M& m) {  // column-major, space-separated
  std::string out;
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    if (i > 0) out += ' ';  // (not (i ? " " : "") + ...: GCC 12's -Wrestrict misfires on that)
    out += hex(m.data()[i]);
  }
  return out;
}

double parse_double(const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw std::invalid_argument("cmaes state: " + name + ": not a number: " + text);
  }
  return v;
}

// `rows` x `cols` numbers, column-major.
Eigen::MatrixXd parse_matrix(const std::map<std::string, std::string>& lines,
                             const std::string& name, Eigen::Index rows, Eigen::Index cols) {
  const auto it = lines.find(name);
  if (it == lines.end()) throw std::invalid_argument("cmaes state: no " + name + " line");
  std::istringstream in(it->second);
  Eigen::MatrixXd m(rows, cols);
  Eigen::Index k = 0;
  for (std::string word; in >> word; ++k) {
    if (k >= m.size()) break;
    m.data()[k] = parse_double(name, word);
  }
  if (k != m.size()) {
    throw std::invalid_argument("cmaes state: " + name + ": expected " + std::to_string(m.size()) +
                                " numbers");
  }
  return m;
}

}  // namespace

Cmaes::Cmaes(const Eigen::VectorXd& x0, double sigma0, int lambda, std::uint64_t seed)
    : n_(static_cast<int>(x0.size())),
      lambda_(lambda > 0 ? lambda
                         : 4 + static_cast<int>(
                                   std::floor(3.0 * std::log(static_cast<double>(
                                                        std::max<Eigen::Index>(1, x0.size())))))),
      mean_(x0.cwiseMax(0.0).cwiseMin(1.0)),
      sigma_(sigma0),
      best_x_(mean_),
      best_cost_(std::numeric_limits<double>::infinity()),
      rng_(seed) {
  if (n_ < 1) throw std::invalid_argument("cmaes: no dimension to search");
  if (lambda_ < 2) throw std::invalid_argument("cmaes: the population must be at least 2");
  if (!(sigma0 > 0.0)) throw std::invalid_argument("cmaes: sigma0 must be > 0");
  const double n = static_cast<double>(n_);
  mu_ = lambda_ / 2;
  weights_.resize(mu_);
  for (int i = 0; i < mu_; ++i) {
    weights_[i] = std::log((static_cast<double>(lambda_) + 1.0) / 2.0) - std::log(i + 1.0);
  }
  weights_ /= weights_.sum();
  mu_eff_ = 1.0 / weights_.squaredNorm();
  c_sigma_ = (mu_eff_ + 2.0) / (n + mu_eff_ + 5.0);
  d_sigma_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff_ - 1.0) / (n + 1.0)) - 1.0) + c_sigma_;
  c_c_ = (4.0 + mu_eff_ / n) / (n + 4.0 + 2.0 * mu_eff_ / n);
  c_1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff_);
  c_mu_ = std::min(1.0 - c_1_,
                   2.0 * (mu_eff_ - 2.0 + 1.0 / mu_eff_) / ((n + 2.0) * (n + 2.0) + mu_eff_));
  chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  cov_ = Eigen::MatrixXd::Identity(n_, n_);
  basis_ = cov_;
  scale_ = Eigen::VectorXd::Ones(n_);
  p_sigma_ = Eigen::VectorXd::Zero(n_);
  p_c_ = Eigen::VectorXd::Zero(n_);
}

double Cmaes::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  auto unit = [&] { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; };  // (0, 1)
  const double u1 = unit(), u2 = unit();
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * 3.14159265358979323846 * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

void Cmaes::decompose() {
  // Symmetrise against round-off, then C = B diag(d^2) B^T.
  cov_ = 0.5 * (cov_ + cov_.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov_);
  basis_ = eig.eigenvectors();
  scale_ = eig.eigenvalues().cwiseMax(1e-20).cwiseSqrt();
}

const std::vector<Eigen::VectorXd>& Cmaes::ask() {
  points_.assign(static_cast<std::size_t>(lambda_), Eigen::VectorXd(n_));
  for (Eigen::VectorXd& x : points_) {
    Eigen::VectorXd z(n_);
    for (int i = 0; i < n_; ++i) z[i] = normal();
    x = mean_ + sigma_ * (basis_ * scale_.cwiseProduct(z));
    for (int i = 0; i < n_; ++i) x[i] = mirror(x[i]);
  }
  asked_ = true;
  return points_;
}

void Cmaes::tell(const std::vector<double>& costs) {
  if (!asked_ || costs.size() != points_.size()) {
    throw std::invalid_argument("cmaes: tell() needs one cost per point of the last ask()");
  }
  for (double c : costs) {
    if (!std::isfinite(c)) throw std::invalid_argument("cmaes: a cost is not finite");
  }
  asked_ = false;
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  // Ties keep the ask order: the ranking, and so the run, is deterministic.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] < costs[b]; });
  if (costs[order[0]] < best_cost_) {
    best_cost_ = costs[order[0]];
    best_x_ = points_[order[0]];
  }

  const Eigen::VectorXd old_mean = mean_;
  // Steps of the mirrored points, in units of sigma.
  Eigen::MatrixXd y(n_, mu_);
  for (int i = 0; i < mu_; ++i)
    y.col(i) = (points_[order[static_cast<std::size_t>(i)]] - old_mean) / sigma_;
  const Eigen::VectorXd y_w = y * weights_;
  mean_ = (old_mean + sigma_ * y_w).cwiseMax(0.0).cwiseMin(1.0);

  // C^(-1/2) y_w = B diag(1/d) B^T y_w.
  const Eigen::VectorXd c_inv_sqrt_y = basis_ * (basis_.transpose() * y_w).cwiseQuotient(scale_);
  p_sigma_ =
      (1.0 - c_sigma_) * p_sigma_ + std::sqrt(c_sigma_ * (2.0 - c_sigma_) * mu_eff_) * c_inv_sqrt_y;
  ++generation_;
  const double norm_ps = p_sigma_.norm();
  const double decay = 1.0 - std::pow(1.0 - c_sigma_, 2.0 * generation_);
  const bool h_sigma = norm_ps / std::sqrt(decay) < (1.4 + 2.0 / (n_ + 1.0)) * chi_n_;
  p_c_ = (1.0 - c_c_) * p_c_ + (h_sigma ? std::sqrt(c_c_ * (2.0 - c_c_) * mu_eff_) : 0.0) * y_w;

  Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n_, n_);
  for (int i = 0; i < mu_; ++i) rank_mu += weights_[i] * y.col(i) * y.col(i).transpose();
  const double lost = h_sigma ? 0.0 : c_c_ * (2.0 - c_c_);
  cov_ = (1.0 - c_1_ - c_mu_) * cov_ + c_1_ * (p_c_ * p_c_.transpose() + lost * cov_) +
         c_mu_ * rank_mu;
  sigma_ *= std::exp(c_sigma_ / d_sigma_ * (norm_ps / chi_n_ - 1.0));
  // A step wider than the box searches nothing more; cap it.
  sigma_ = std::min(sigma_, 1.0);
  decompose();
}

}  // namespace juggler::tune

namespace juggler::tune {

std::string Cmaes::state() const {
  if (asked_) throw std::logic_error("cmaes: state() between ask() and tell()");
  std::ostringstream rng;
  rng << rng_;
  std::string out;
  auto line = [&](const char* name, const std::string& value) {
    out += "cmaes.";
    out += name;
    out += '=';
    out += value;
    out += '\n';
  };
  line("n", std::to_string(n_));
  line("lambda", std::to_string(lambda_));
  line("generation", std::to_string(generation_));
  line("sigma", hex(sigma_));
  line("mean", hex_all(mean_));
  line("cov", hex_all(cov_));
  line("basis", hex_all(basis_));
  line("scale", hex_all(scale_));
  line("p_sigma", hex_all(p_sigma_));
  line("p_c", hex_all(p_c_));
  line("best_x", hex_all(best_x_));
  line("best_cost", hex(best_cost_));
  line("has_spare", has_spare_ ? "1" : "0");
  line("spare", hex(spare_));
  line("rng", rng.str());
  return out;
}

void Cmaes::restore(const std::string& text) {
  std::map<std::string, std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos && line.rfind("cmaes.", 0) == 0)
      lines[line.substr(6, eq - 6)] = line.substr(eq + 1);
  }
  auto scalar = [&](const std::string& name) { return parse_matrix(lines, name, 1, 1)(0, 0); };
  const double n = scalar("n"), lambda = scalar("lambda");
  if (n != static_cast<double>(n_) || lambda != static_cast<double>(lambda_)) {
    throw std::invalid_argument("cmaes state: dimension " +
                                std::to_string(static_cast<long long>(n)) + " and population " +
                                std::to_string(static_cast<long long>(lambda)) + " do not fit " +
                                std::to_string(n_) + " and " + std::to_string(lambda_));
  }
  const Eigen::Index d = n_;
  const double generation = scalar("generation"), sigma = scalar("sigma");
  const Eigen::VectorXd mean = parse_matrix(lines, "mean", d, 1),
                        scale = parse_matrix(lines, "scale", d, 1),
                        p_sigma = parse_matrix(lines, "p_sigma", d, 1),
                        p_c = parse_matrix(lines, "p_c", d, 1),
                        best_x = parse_matrix(lines, "best_x", d, 1);
  const Eigen::MatrixXd cov = parse_matrix(lines, "cov", d, d),
                        basis = parse_matrix(lines, "basis", d, d);
  const double best_cost = scalar("best_cost"), has_spare = scalar("has_spare"),
               spare = scalar("spare");
  std::mt19937_64 rng;
  const auto r = lines.find("rng");
  if (r == lines.end()) throw std::invalid_argument("cmaes state: no rng line");
  std::istringstream rng_in(r->second);
  rng_in >> rng;
  if (rng_in.fail()) throw std::invalid_argument("cmaes state: rng: not a generator state");
  generation_ = static_cast<int>(generation);
  sigma_ = sigma;
  mean_ = mean;
  cov_ = cov;
  basis_ = basis;
  scale_ = scale;
  p_sigma_ = p_sigma;
  p_c_ = p_c;
  best_x_ = best_x;
  best_cost_ = best_cost;
  has_spare_ = has_spare != 0.0;
  spare_ = spare;
  rng_ = rng;
  asked_ = false;
}

}  // namespace juggler::tune
