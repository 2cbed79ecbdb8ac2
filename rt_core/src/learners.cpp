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
// Online radius (docs/estimator.md): which samples each side of a contact is fitted to, when a
// bounce is measured, and where the two flights must meet.
constexpr hal::Nanos kContactMargin_ns = 10'000'000;  // samples this near the contact are left out
constexpr hal::Nanos kSideWindow_ns = 200'000'000;    // each side's samples span at most this
constexpr int kMinSideSamples = 5;
constexpr double kMinSideSpan_s = 0.04;
constexpr hal::Nanos kMaxMeetShift_ns = 20'000'000;  // the flights meet this near the contact
constexpr hal::Nanos kRefitShift_ns = 2'000'000;     // ... and are fitted again if beyond this
constexpr hal::Nanos kFaceSpacing_ns = 900'000;      // paddle states kept at least this apart
constexpr hal::Nanos kFacesAfter_ns = 30'000'000;    // kept this long after the contact
constexpr hal::Nanos kFaceExtrapolation_ns = 2'000'000;
constexpr hal::Nanos kBounceGiveUp_ns = 500'000'000;
constexpr double kOutlierSigmas = 4.0;
constexpr double kMinMeetSpeed_mps = 0.5;  // the flights' vertical speeds must differ this much
constexpr int kRadiusFitSteps = 2;
constexpr int kBouncesBeforeRadius = 3;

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

bool fit_heights(const HeightSample* samples, int n, bool anchor_at_end, double t_anchor_s,
                 double vh2, double g, bool fit_k, int steps, HeightFit& fit,
                 double* residual_m) noexcept {
  // The height and its sensitivities to v_z (at the anchor) and to k are integrated from the
  // anchor through the samples, the nearest first.
  using Vec6d = Eigen::Matrix<double, 6, 1>;  // z, vz, dz/dvz_a, dvz/dvz_a, dz/dk, dvz/dk
  const double dir = anchor_at_end ? -1.0 : 1.0;
  double z_a = fit.z_m;
  double vz_a = fit.vz_mps;
  double k = fit.k_per_m;
  double variance = 0.0;
  for (int step = 0; step < steps; ++step) {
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
    double t = t_anchor_s;
    Mat3 A = Mat3::Zero();
    Vec3 b = Vec3::Zero();
    for (int j = 0; j < n; ++j) {
      const int i = anchor_at_end ? n - 1 - j : j;
      const HeightSample& s = samples[i];
      while (dir * (s.t_s - t) > 1e-12) {
        const double h = dir * std::min(kMaxStep_s, dir * (s.t_s - t));
        const Vec6d k1 = deriv1(y);
        const Vec6d k2 = deriv1(y + 0.5 * h * k1);
        const Vec6d k3 = deriv1(y + 0.5 * h * k2);
        const Vec6d k4 = deriv1(y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += h;
      }
      const Vec3 row(1.0, y[2], fit_k ? y[4] : 0.0);
      A.noalias() += s.weight * row * row.transpose();
      b += s.weight * (s.z_m - y[0]) * row;
      if (residual_m != nullptr) residual_m[i] = s.z_m - y[0];
    }
    if (!fit_k) A(2, 2) = A(0, 0);  // k held: its row and column decouple, its step is 0
    const Eigen::LDLT<Mat3> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
    const Vec3 dx = ldlt.solve(b);
    if (!dx.allFinite()) return false;
    z_a += dx[0];
    vz_a += dx[1];
    k += dx[2];
    if (fit_k) variance = ldlt.solve(Vec3::UnitZ()).z();  // (A^-1)_kk: k's variance
  }
  fit = HeightFit{z_a, vz_a, k, variance};
  return std::isfinite(z_a) && std::isfinite(vz_a) && std::isfinite(k);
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
  // Parameters: the height and vertical speed at the anchor (the flight's latest sample), and k.
  HeightFit f;
  f.z_m = flight_.anchor.z();
  f.vz_mps = flight_.anchor[5];
  f.k_per_m = estimate_.value_per_m;
  const double vh2 = flight_.anchor.segment<2>(3).squaredNorm();
  if (!fit_heights(flight_.s, flight_.n, true, flight_.anchor_t_s, vh2, g, true, kDragFitSteps, f,
                   nullptr)) {
    return false;
  }
  k_per_m = f.k_per_m;
  variance = f.k_variance;
  return std::isfinite(k_per_m) && variance > 0.0 && std::isfinite(variance);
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

// --- radius --------------------------------------------------------------------------------

namespace {

// The ball state `x` at time `from_s`, integrated to `to_s` under gravity and drag.
BallState flight_to(BallState x, double from_s, double to_s, double g, double k) noexcept {
  double t = from_s;
  while (std::abs(to_s - t) > 1e-12) {
    const double h = std::clamp(to_s - t, -kMaxStep_s, kMaxStep_s);
    x = flight_step(x, h, g, k);
    t += h;
  }
  return x;
}

}  // namespace

RadiusLearner::RadiusLearner(const EstimatorParams& params) noexcept : params_(params) {
  estimate_.value_m = params_.ball_radius_m;
}

void RadiusLearner::on_paddle(hal::Nanos now, const Vec3& point_m, const Vec3& normal,
                              const Vec3& v_mps) noexcept {
  if (!params_.radius_online) return;
  const FaceSample& last = faces_[(faces_next_ + kFaces - 1) % kFaces];
  if (faces_n_ > 0 && now < last.t) faces_n_ = 0;  // a new time base: the history is stale
  if (faces_n_ == 0 || now - last.t >= kFaceSpacing_ns) {
    faces_[faces_next_] = FaceSample{now, point_m, normal, v_mps};
    faces_next_ = (faces_next_ + 1) % kFaces;
    faces_n_ = std::min(faces_n_ + 1, kFaces);
  }
  if (pending_ && snapshot_n_ == 0 && now >= contact_ + kFacesAfter_ns) {
    const int oldest = (faces_next_ - faces_n_ + kFaces) % kFaces;
    for (int i = 0; i < faces_n_; ++i) snapshot_[i] = faces_[(oldest + i) % kFaces];
    snapshot_n_ = faces_n_;
  }
}

void RadiusLearner::on_impact(hal::Nanos t, double g, double k) noexcept {
  if (!params_.radius_online) return;
  if (pending_) {  // cut short: measured with the samples it has
    next_seen_ = true;
    next_ = t;
    if (snapshot_n_ > 0) {
      measure(g, k);
    } else {
      ++counters_.bounces_skipped;
    }
  }
  have_previous_ = have_contact_;
  previous_ = contact_;
  have_contact_ = true;
  pending_ = true;
  contact_ = t;
  next_seen_ = false;
  snapshot_n_ = 0;
  outgoing_ = 0;
}

void RadiusLearner::cancel() noexcept {
  if (pending_) ++counters_.bounces_skipped;
  pending_ = false;
  have_previous_ = false;
  have_contact_ = false;
  ring_n_ = 0;
}

void RadiusLearner::on_fused(hal::Nanos t, const Vec3& p_m, double sigma_m, double g,
                             double k) noexcept {
  if (!params_.radius_online) return;
  ring_[ring_next_] = Sample{t, p_m, 1.0 / (sigma_m * sigma_m)};
  ring_next_ = (ring_next_ + 1) % kMaxSamples;
  ring_n_ = std::min(ring_n_ + 1, kMaxSamples);
  if (!pending_) return;
  if (t >= contact_ + kContactMargin_ns) ++outgoing_;
  if (snapshot_n_ == 0) {
    if (t > contact_ + kBounceGiveUp_ns) {
      pending_ = false;
      ++counters_.bounces_skipped;
    }
    return;
  }
  if (outgoing_ >= kMaxSide || t >= contact_ + kContactMargin_ns + kSideWindow_ns) measure(g, k);
}

bool RadiusLearner::collect(hal::Nanos t_c, bool incoming, Side& side) const noexcept {
  side.n = 0;
  const int oldest = (ring_next_ - ring_n_ + kMaxSamples) % kMaxSamples;
  if (incoming) {
    // The newest samples before the contact, back to the previous contact's margin.
    hal::Nanos from = t_c - kContactMargin_ns - kSideWindow_ns;
    if (have_previous_) from = std::max(from, previous_ + kContactMargin_ns);
    int picked[kMaxSide];
    for (int j = ring_n_ - 1; j >= 0 && side.n < kMaxSide; --j) {
      const int i = (oldest + j) % kMaxSamples;
      if (ring_[i].t > t_c - kContactMargin_ns) continue;
      if (ring_[i].t < from) break;
      picked[side.n++] = i;
    }
    for (int j = 0; j < side.n; ++j) {  // chronological
      const Sample& s = ring_[picked[side.n - 1 - j]];
      side.z[j] = HeightSample{hal::to_seconds(s.t - t_c), s.p_m.z(), s.weight};
      side.xy_m[j] = s.p_m.head<2>();
    }
  } else {
    hal::Nanos to = t_c + kContactMargin_ns + kSideWindow_ns;
    if (next_seen_) to = std::min(to, next_ - kContactMargin_ns);
    for (int j = 0; j < ring_n_ && side.n < kMaxSide; ++j) {
      const Sample& s = ring_[(oldest + j) % kMaxSamples];
      if (s.t < t_c + kContactMargin_ns) continue;
      if (s.t > to) break;
      side.z[side.n] = HeightSample{hal::to_seconds(s.t - t_c), s.p_m.z(), s.weight};
      side.xy_m[side.n++] = s.p_m.head<2>();
    }
  }
  return side.n >= kMinSideSamples && side.z[side.n - 1].t_s - side.z[0].t_s >= kMinSideSpan_s;
}

bool RadiusLearner::fit_side(Side& side, bool incoming, double g, double k, BallState& anchor,
                             double& t_anchor_s) noexcept {
  for (int pass = 0; pass < 2; ++pass) {
    if (side.n < kMinSideSamples) return false;
    t_anchor_s = incoming ? side.z[side.n - 1].t_s : side.z[0].t_s;
    // A start without drag: weighted least squares of z + g dt^2 / 2 (and x, y) on [1, dt].
    Eigen::Matrix2d A = Eigen::Matrix2d::Zero();
    Eigen::Matrix<double, 2, 3> b = Eigen::Matrix<double, 2, 3>::Zero();
    for (int i = 0; i < side.n; ++i) {
      const HeightSample& s = side.z[i];
      const double dt = s.t_s - t_anchor_s;
      const Eigen::Vector2d row(1.0, dt);
      A.noalias() += s.weight * row * row.transpose();
      const Vec3 value(side.xy_m[i].x(), side.xy_m[i].y(), s.z_m + 0.5 * g * dt * dt);
      b.noalias() += s.weight * row * value.transpose();
    }
    const Eigen::LDLT<Eigen::Matrix2d> ldlt(A);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
    const Eigen::Matrix<double, 2, 3> line = ldlt.solve(b);  // rows: value, rate at the anchor
    HeightFit f{line(0, 2), line(1, 2), k, 0.0};
    const double vh2 = line.block<1, 2>(1, 0).squaredNorm();
    double residual_m[kMaxSide];
    if (!fit_heights(side.z, side.n, incoming, t_anchor_s, vh2, g, false, kRadiusFitSteps, f,
                     residual_m)) {
      return false;
    }
    anchor << line(0, 0), line(0, 1), f.z_m, line(1, 0), line(1, 1), f.vz_mps;
    if (!anchor.allFinite()) return false;
    // Samples far off the fit (a reflection, a sample inside the contact) are left out once.
    int kept = 0;
    for (int i = 0; i < side.n; ++i) {
      if (std::abs(residual_m[i]) * std::sqrt(side.z[i].weight) > kOutlierSigmas) continue;
      side.z[kept] = side.z[i];
      side.xy_m[kept++] = side.xy_m[i];
    }
    if (kept == side.n) return true;
    side.n = kept;
  }
  return side.n >= kMinSideSamples;
}

bool RadiusLearner::face_at(hal::Nanos t, FaceSample& face) const noexcept {
  if (snapshot_n_ == 0 || t < snapshot_[0].t) return false;
  int i = 0;
  while (i + 1 < snapshot_n_ && snapshot_[i + 1].t <= t) ++i;
  const FaceSample& a = snapshot_[i];
  if (i + 1 == snapshot_n_) {  // past the last: extrapolated a little with its velocity
    if (t - a.t > kFaceExtrapolation_ns) return false;
    face = a;
    face.point_m += a.v_mps * hal::to_seconds(t - a.t);
    return true;
  }
  const FaceSample& b = snapshot_[i + 1];
  const double w = hal::to_seconds(t - a.t) / hal::to_seconds(b.t - a.t);
  face.t = t;
  face.point_m = a.point_m + w * (b.point_m - a.point_m);
  face.normal = (a.normal + w * (b.normal - a.normal)).normalized();
  face.v_mps = a.v_mps + w * (b.v_mps - a.v_mps);
  return true;
}

bool RadiusLearner::contact_height(hal::Nanos t_c, double g, double k, double& height_m,
                                   hal::Nanos& t_meet) const noexcept {
  Side in, out;
  if (!collect(t_c, true, in) || !collect(t_c, false, out)) return false;
  BallState a_in, a_out;
  double t_in = 0.0, t_out = 0.0;
  if (!fit_side(in, true, g, k, a_in, t_in) || !fit_side(out, false, g, k, a_out, t_out)) {
    return false;
  }
  // Newton on the time where the heights meet: z_in - z_out falls at v_in,z - v_out,z.
  double tau = 0.0;
  BallState x_in = a_in, x_out = a_out;
  for (int it = 0; it < 8; ++it) {
    x_in = flight_to(a_in, t_in, tau, g, k);
    x_out = flight_to(a_out, t_out, tau, g, k);
    const double slope = x_in[5] - x_out[5];
    if (!(slope < -kMinMeetSpeed_mps)) return false;
    const double step = std::clamp(-(x_in.z() - x_out.z()) / slope, -0.01, 0.01);
    tau += step;
    if (std::abs(step) < 1e-7) break;
  }
  x_in = flight_to(a_in, t_in, tau, g, k);
  x_out = flight_to(a_out, t_out, tau, g, k);
  if (!(std::abs(tau) <= hal::to_seconds(kMaxMeetShift_ns)) || !x_in.allFinite() ||
      !x_out.allFinite()) {
    return false;
  }
  t_meet = t_c + hal::to_nanos(tau);
  FaceSample face;
  if (!face_at(t_meet, face)) return false;
  const Vec3 meet = 0.5 * (x_in.head<3>() + x_out.head<3>());
  height_m = (meet - face.point_m).dot(face.normal);
  return std::isfinite(height_m);
}

void RadiusLearner::measure(double g, double k) noexcept {
  pending_ = false;
  // The samples left out near the contact as predicted; if the flights meet elsewhere (the
  // prediction uses the radius in use), once more with them left out near where they meet.
  double height_m = 0.0;
  hal::Nanos t_meet = 0, t_again = 0;
  bool ok = contact_height(contact_, g, k, height_m, t_meet);
  if (ok && std::abs(t_meet - contact_) > kRefitShift_ns) {
    ok = contact_height(t_meet, g, k, height_m, t_again) &&
         std::abs(t_again - t_meet) <= kMaxMeetShift_ns / 4;
  }
  if (!ok) {
    ++counters_.bounces_skipped;
    return;
  }
  if (!(height_m >= params_.radius_min_m && height_m <= params_.radius_max_m)) {
    ++counters_.rejected;
    return;
  }
  add(height_m);
}

void RadiusLearner::add(double r) noexcept {
  window_.add(r, params_.radius_window);
  ++counters_.measured;
  estimate_.last_m = r;
  if (counters_.measured < static_cast<std::uint32_t>(kBouncesBeforeRadius)) return;
  estimate_.value_m = window_.median();
  estimate_.online = true;
}

}  // namespace juggler::core
