#include "juggler/core/learners.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>

namespace juggler::core {
namespace {

constexpr double kMaxStep_s = 0.005;  // RK4 with drag: sub-micrometre over a 5 ms step
// Online restitution (docs/estimator.md): which bounces are measured, and when.
constexpr double kMinApproachSpeed_mps = 0.5;
constexpr int kMinSamplesAfterBounce = 3;
constexpr hal::Nanos kMinTimeAfterBounce_ns = 40'000'000;
constexpr int kBouncesBeforeOnline = 3;
// Online drag (docs/estimator.md): which samples belong to a flight, and which flights are fitted.
constexpr hal::Nanos kFlightContactMargin_ns = 8'000'000;
constexpr int kMinFlightSamples = 8;
constexpr double kMinFlightSpan_s = 0.25;
constexpr int kFlightsBeforeOnline = 3;
constexpr int kDragFitSteps = 2;  // Gauss-Newton steps
constexpr hal::Nanos kNoEnd = std::numeric_limits<hal::Nanos>::max();
// A flight enters the weighted mean if within this many of its standard errors (plus the floor)
// of the window's median.
constexpr double kDragGateSigmas = 3.0;
constexpr double kDragGateFloor_per_m = 0.005;

BallState flight_deriv(const BallState& x, double g, double k) noexcept {
  const Vec3 v = x.tail<3>();
  BallState dx;
  dx.head<3>() = v;
  dx.tail<3>() = -g * Vec3::UnitZ() - k * v.norm() * v;
  return dx;
}

}  // namespace

BallState flight_step(const BallState& x, double h, double g, double k) noexcept {
  const BallState k1 = flight_deriv(x, g, k);
  const BallState k2 = flight_deriv(x + 0.5 * h * k1, g, k);
  const BallState k3 = flight_deriv(x + 0.5 * h * k2, g, k);
  const BallState k4 = flight_deriv(x + h * k3, g, k);
  return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

template <int N>
void MedianWindow<N>::add(double value, int window) noexcept {
  window = std::clamp(window, 1, N);
  ring[next] = value;
  next = (next + 1) % window;
  count = std::min(count + 1, window);
}

template <int N>
double MedianWindow<N>::median() const noexcept {
  double sorted[N];
  std::copy(ring, ring + count, sorted);
  const int mid = count / 2;
  std::nth_element(sorted, sorted + mid, sorted + count);
  double m = sorted[mid];
  if (count % 2 == 0) {  // the mean of the two middle ones: the lower is the largest below
    m = 0.5 * (m + *std::max_element(sorted, sorted + mid));
  }
  return m;
}

template struct MedianWindow<RestitutionLearner::kMaxWindow>;
template struct MedianWindow<DragLearner::kMaxWindow>;

// --- restitution ---------------------------------------------------------------------------

RestitutionLearner::RestitutionLearner(const EstimatorParams& params) noexcept : params_(params) {
  estimate_.value = params_.restitution;
}

void RestitutionLearner::on_impact(const PredictedImpact& impact) noexcept {
  pending_ = params_.restitution_online;
  bounce_ = impact;
  samples_after_ = 0;
}

void RestitutionLearner::on_fused(hal::Nanos t, const BallState& x_fused, double g,
                                  double k) noexcept {
  if (!pending_ || t <= bounce_.t) return;
  ++samples_after_;
  const Vec3& n = bounce_.normal;
  if (samples_after_ < kMinSamplesAfterBounce || t - bounce_.t < kMinTimeAfterBounce_ns ||
      x_fused.tail<3>().dot(n) > 0.0) {
    return;  // still rising: the flight so far keeps refining the outgoing velocity
  }
  pending_ = false;
  // The fitted flight, integrated back to the contact (gravity and drag run backward as well).
  BallState x = x_fused;
  double left_s = hal::to_seconds(t - bounce_.t);
  while (left_s > 1e-12) {
    const double h = std::min(kMaxStep_s, left_s);
    x = flight_step(x, -h, g, k);
    left_s -= h;
  }
  const double approach = (bounce_.v_in_mps - bounce_.paddle_v_mps).dot(n);
  if (!(approach < -kMinApproachSpeed_mps) || !x.allFinite()) return;
  const double e = -(x.tail<3>() - bounce_.paddle_v_mps).dot(n) / approach;
  if (!(e >= params_.restitution_min && e <= params_.restitution_max)) {
    ++counters_.rejected;
    return;
  }
  add(e);
}

void RestitutionLearner::add(double e) noexcept {
  window_.add(e, params_.restitution_window);
  ++counters_.measured;
  estimate_.last = e;
  if (counters_.measured < static_cast<std::uint32_t>(kBouncesBeforeOnline)) return;
  estimate_.value = window_.median();
  estimate_.online = true;
}

// --- drag ----------------------------------------------------------------------------------

DragLearner::DragLearner(const EstimatorParams& params) noexcept : params_(params) {
  estimate_.value_per_m = params_.drag_per_m;
}

void DragLearner::on_impact(hal::Nanos t) noexcept {
  if (!params_.drag_online) return;
  if (flight_.active) flight_.end = std::min(flight_.end, t - kFlightContactMargin_ns);
  next_ = true;
  next_t0_ = t;
}

void DragLearner::drop() noexcept {
  if (flight_.active) ++counters_.flights_skipped;
  flight_.active = false;
  next_ = false;
}

void DragLearner::on_fused(hal::Nanos t, const BallState& x, double z_m, double sigma_m,
                           double g) noexcept {
  if (!params_.drag_online) return;
  if (flight_.active && t >= flight_.end) finish(g);
  if (!flight_.active && next_ && t >= next_t0_ + kFlightContactMargin_ns) {
    next_ = false;
    flight_.active = true;
    flight_.t0 = next_t0_;
    flight_.end = kNoEnd;
    flight_.stride = 1;
    flight_.phase = 0;
    flight_.n = 0;
  }
  if (!flight_.active || t < flight_.t0 + kFlightContactMargin_ns || t >= flight_.end) return;
  const double t_s = hal::to_seconds(t - flight_.t0);
  flight_.anchor_t_s = t_s;
  flight_.anchor = x;
  if (++flight_.phase < flight_.stride) return;
  flight_.phase = 0;
  if (flight_.n == kMaxFlightSamples) {  // keep every other sample from now on
    for (int i = 1; 2 * i < flight_.n; ++i) flight_.s[i] = flight_.s[2 * i];
    flight_.n = (flight_.n + 1) / 2;
    flight_.stride *= 2;
  }
  flight_.s[flight_.n++] = Sample{t_s, z_m, 1.0 / (sigma_m * sigma_m)};
}

bool DragLearner::fit(double g, double& k_per_m, double& variance) const noexcept {
  // Parameters: the height and vertical speed at the anchor, and k. The height and its
  // sensitivities to v_z (at the anchor) and to k are integrated backward from the anchor.
  using Vec6d = Eigen::Matrix<double, 6, 1>;  // z, vz, dz/dvz_a, dvz/dvz_a, dz/dk, dvz/dk
  const double vh2 = flight_.anchor.segment<2>(3).squaredNorm();
  double z_a = flight_.anchor.z();
  double vz_a = flight_.anchor[5];
  double k = estimate_.value_per_m;
  for (int step = 0; step < kDragFitSteps; ++step) {
    auto deriv1 = [&](const Vec6d& y) -> Vec6d {
      const double vz = y[1];
      const double speed = std::sqrt(vz * vz + vh2);
      // d(-k |v| vz)/dvz with the horizontal speed held
      const double J = speed > 0.0 ? -k * (speed + vz * vz / speed) : 0.0;
      Vec6d d;
      d << vz, -g - k * speed * vz, y[3], J * y[3], y[5], J * y[5] - speed * vz;
      return d;
    };
    Vec6d y;
    y << z_a, vz_a, 0.0, 1.0, 0.0, 0.0;
    double t = flight_.anchor_t_s;
    Mat3 A = Mat3::Zero();
    Vec3 b = Vec3::Zero();
    for (int i = flight_.n - 1; i >= 0; --i) {
      const Sample& s = flight_.s[i];
      while (t - s.t_s > 1e-12) {
        const double h = -std::min(kMaxStep_s, t - s.t_s);
        const Vec6d k1 = deriv1(y);
        const Vec6d k2 = deriv1(y + 0.5 * h * k1);
        const Vec6d k3 = deriv1(y + 0.5 * h * k2);
        const Vec6d k4 = deriv1(y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += h;
      }
      const Vec3 row(1.0, y[2], y[4]);
      A.noalias() += s.weight * row * row.transpose();
      b += s.weight * (s.z_m - y[0]) * row;
    }
    const Eigen::LDLT<Mat3> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
    const Vec3 dx = ldlt.solve(b);
    if (!dx.allFinite()) return false;
    z_a += dx[0];
    vz_a += dx[1];
    k += dx[2];
    variance = ldlt.solve(Vec3::UnitZ()).z();  // (A^-1)_kk: k's variance for the weights given
  }
  k_per_m = k;
  return std::isfinite(k) && variance > 0.0 && std::isfinite(variance);
}

void DragLearner::finish(double g) noexcept {
  flight_.active = false;
  const bool enough = flight_.n >= kMinFlightSamples &&
                      flight_.s[flight_.n - 1].t_s - flight_.s[0].t_s >= kMinFlightSpan_s;
  double k = 0.0, variance = 0.0;
  if (!enough || !fit(g, k, variance)) {
    ++counters_.flights_skipped;
    return;
  }
  if (!(k >= params_.drag_min && k <= params_.drag_max)) {
    ++counters_.rejected;
    return;
  }
  variance_[window_.next] = variance;
  window_.add(k, params_.drag_window);
  ++counters_.measured;
  estimate_.last_per_m = k;
  if (counters_.measured < static_cast<std::uint32_t>(kFlightsBeforeOnline)) return;
  // The flights' inverse-variance weighted mean, of those near the window's median: one flight
  // is noisy and its noise depends on its length, a median alone wastes the good flights.
  const double median = window_.median();
  double sum_w = 0.0, sum_wk = 0.0;
  for (int i = 0; i < window_.count; ++i) {
    const double sd = std::sqrt(variance_[i]);
    if (std::abs(window_.ring[i] - median) > kDragGateSigmas * sd + kDragGateFloor_per_m) continue;
    sum_w += 1.0 / variance_[i];
    sum_wk += window_.ring[i] / variance_[i];
  }
  estimate_.value_per_m = std::max(sum_w > 0.0 ? sum_wk / sum_w : median, 0.0);
  estimate_.online = true;
}

}  // namespace juggler::core
