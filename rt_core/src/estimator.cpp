#include "juggler/core/estimator.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace juggler::core {
namespace {

using Mat6x3 = Eigen::Matrix<double, 6, 3>;

constexpr double kMaxStep_s = 0.005;  // RK4 with drag: sub-micrometre over a 5 ms step
constexpr double kGapsBeforeCoasting = 3.0;
constexpr double kGapSmoothing = 0.1;  // EMA weight of one new inter-observation gap
// Later re-predictions of one impact (from newer data, a newer paddle state) land within this
// of the first; two real impacts this close would be chatter of a ball at rest on the paddle.
constexpr hal::Nanos kSameImpactWindow_ns = 50'000'000;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A track does not start with the ball this close to the paddle face (plus what it covers).
constexpr double kNearFaceMargin_m = 0.01;
// A seq that drops to below kSeqNearZero, or by more than kSeqFarBack, means the tracker
// restarted; a smaller step back is reordering.
constexpr std::uint32_t kSeqNearZero = 8;
constexpr std::uint32_t kSeqFarBack = 1000;
// After a restart, a stream whose latency seems to have changed by more than this has had its
// clock stepped: its stamps are moved back onto the latency learned before.
constexpr double kLatencyStepTolerance_s = 0.02;
double sqrt_largest_eigenvalue(const Mat3& block) noexcept {
  Eigen::SelfAdjointEigenSolver<Mat3> es;
  es.computeDirect(block, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()));
}

bool valid(const hal::BallObservation& z) noexcept {
  return z.position_m.map().allFinite() && std::isfinite(z.sigma_m) && z.sigma_m >= 0.0F;
}

}  // namespace

const char* to_string(EstimatorHealth h) noexcept {
  switch (h) {
    case EstimatorHealth::kNoTrack: return "NO_TRACK";
    case EstimatorHealth::kTracking: return "TRACKING";
    case EstimatorHealth::kCoasting: return "COASTING";
    case EstimatorHealth::kLost: return "LOST";
    case EstimatorHealth::kReacquiring: return "REACQUIRING";
  }
  return "?";
}

BallEstimator::BallEstimator(const EstimatorParams& params) noexcept
    : params_(params), restitution_(params), drag_(params), radius_(params) {}

void BallEstimator::reset() noexcept { *this = BallEstimator(params_); }

double BallEstimator::sigma_of(const hal::BallObservation& z) const noexcept {
  return std::max(static_cast<double>(z.sigma_m), params_.min_sigma_m);
}

double BallEstimator::process_noise_density() const noexcept {
  // process_accel_sigma is sigma_a of the discrete white-noise acceleration model at the
  // tracker's sample period T; as a continuous density q = sigma_a^2 T the covariance no
  // longer depends on how a gap is cut into integration steps.
  return params_.process_accel_sigma * params_.process_accel_sigma * gap_s_;
}

BallEstimator::Vec6 BallEstimator::deriv(const Vec6& x) const noexcept {
  const Vec3 v = x.tail<3>();
  Vec6 dx;
  dx.head<3>() = v;
  dx.tail<3>() = -params_.gravity_mps2 * Vec3::UnitZ() - drag_per_m() * v.norm() * v;
  return dx;
}

BallEstimator::Vec6 BallEstimator::rk4(const Vec6& x, double h) const noexcept {
  return flight_step(x, h, params_.gravity_mps2, drag_per_m());
}

void BallEstimator::propagate_covariance(Mat6& P, const Vec6& x, double h) const noexcept {
  // F = exp(A h) to second order, A = [0 I; 0 D], D = d(-k|v|v)/dv = -k (|v| I + v v^T / |v|).
  const Vec3 v = x.tail<3>();
  const double speed = v.norm();
  Mat3 D = Mat3::Zero();
  if (speed > 0.0) D = -drag_per_m() * (speed * Mat3::Identity() + v * v.transpose() / speed);
  Mat6 F = Mat6::Identity();
  F.topRightCorner<3, 3>() = h * Mat3::Identity() + 0.5 * h * h * D;
  F.bottomRightCorner<3, 3>() = Mat3::Identity() + h * D + 0.5 * h * h * D * D;
  const double q = process_noise_density();
  Mat6 Q = Mat6::Zero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(q * h * h * h / 3.0);
  Q.topRightCorner<3, 3>().diagonal().setConstant(q * h * h / 2.0);
  Q.bottomLeftCorner<3, 3>().diagonal().setConstant(q * h * h / 2.0);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(q * h);
  P = F * P * F.transpose() + Q;
}

void BallEstimator::predict(Vec6& x, Mat6& P, hal::Nanos t0, hal::Nanos t1, const Face& face,
                            hal::Nanos now, Contacts& contacts) const noexcept {
  const double r = ball_radius_m();
  const double t0_rel_s = hal::to_seconds(t0 - now);  // the paddle is extrapolated from `now`
  const double total_s = hal::to_seconds(t1 - t0);
  // Ball centre relative to the (moving) face, tau seconds after t0.
  auto from_face = [&](const Vec6& s, double tau) -> Vec3 {
    return s.head<3>() - face.point_m - face.v_mps * (t0_rel_s + tau);
  };
  double tau = 0.0;
  while (total_s - tau > 1e-12) {
    double h = std::min(kMaxStep_s, total_s - tau);
    Vec6 next = rk4(x, h);
    bool impact = false;
    if (face.present && contacts.n < Contacts::kMax) {
      const double d0 = from_face(x, tau).dot(face.n);
      const double d1 = from_face(next, tau + h).dot(face.n);
      if (d0 >= r && d1 < r) {
        const double frac = (d0 - r) / (d0 - d1);  // contact inside this step, linearly
        const Vec6 at = rk4(x, frac * h);
        const Vec3 rel = from_face(at, tau + frac * h);
        const Vec3 lateral = rel - rel.dot(face.n) * face.n;
        const bool approaching = (at.tail<3>() - face.v_mps).dot(face.n) < 0.0;
        if (approaching && lateral.norm() <= face.reach_m) {
          h *= frac;
          next = at;
          impact = true;
        }
      }
    }
    propagate_covariance(P, x, h);
    x = next;
    tau += h;
    if (impact) {
      // Impact map on the velocity relative to the paddle: v_n' = -e v_n, tangential kept.
      const Mat3 M = Mat3::Identity() - (1.0 + restitution()) * face.n * face.n.transpose();
      contacts.v_in_mps[contacts.n] = x.tail<3>();
      contacts.normal[contacts.n] = face.n;
      contacts.paddle_v_mps[contacts.n] = face.v_mps;
      x.tail<3>() = face.v_mps + M * (x.tail<3>() - face.v_mps);
      P.rightCols<3>() = (P.rightCols<3>() * M.transpose()).eval();
      P.bottomRows<3>() = (M * P.bottomRows<3>()).eval();
      P.bottomRightCorner<3, 3>().diagonal().array() +=
          params_.impact_velocity_sigma * params_.impact_velocity_sigma;
      contacts.t[contacts.n++] = t0 + hal::to_nanos(tau);
    }
  }
}

void BallEstimator::note_impacts(const Contacts& c) noexcept {
  for (int i = 0; i < c.n; ++i) {
    if (have_reported_impact_ && c.t[i] <= reported_impact_ + kSameImpactWindow_ns) {
      reported_impact_ = std::max(reported_impact_, c.t[i]);
      continue;
    }
    have_reported_impact_ = true;
    reported_impact_ = c.t[i];
    impact_this_cycle_ = true;
    ++counters_.impacts;
    restitution_.on_impact({c.t[i], c.v_in_mps[i], c.normal[i], c.paddle_v_mps[i]});
    drag_.on_impact(c.t[i]);
    radius_.on_impact(c.t[i], params_.gravity_mps2, drag_per_m());
  }
}

void BallEstimator::cancel_learning() noexcept {
  restitution_.cancel();
  drag_.drop();
  radius_.cancel();
}

void BallEstimator::Samples::push(const hal::BallObservation& s, hal::Nanos max_gap_ns) noexcept {
  if (n > 0 && (s.capture_stamp_ns <= z[n - 1].capture_stamp_ns ||
                s.capture_stamp_ns - z[n - 1].capture_stamp_ns > max_gap_ns)) {
    n = 0;
  }
  if (n == kMax) drop_oldest();
  z[n++] = s;
}

void BallEstimator::Samples::drop_oldest() noexcept {
  for (int i = 1; i < n; ++i) z[i - 1] = z[i];
  if (n > 0) --n;
}

void BallEstimator::accept(const hal::BallObservation& z, hal::Nanos now) noexcept {
  have_last_ = true;
  last_stamp_ = z.capture_stamp_ns;
  last_seq_ = z.seq;
  last_accept_now_ = now;
  const double age_s = hal::to_seconds(now - z.capture_stamp_ns);
  age_s_ = have_age_ ? age_s_ + kGapSmoothing * (age_s - age_s_) : age_s;
  have_age_ = true;
}

bool BallEstimator::free_flight(const Samples& s, const Face& face, hal::Nanos now) const noexcept {
  const hal::BallObservation& a = s.z[0];
  const hal::BallObservation& b = s.z[1];
  const hal::BallObservation& c = s.z[2];
  const double h1 = hal::to_seconds(b.capture_stamp_ns - a.capture_stamp_ns);
  const double h2 = hal::to_seconds(c.capture_stamp_ns - b.capture_stamp_ns);
  const double T = h1 + h2;
  const Vec3 pa = a.position_m.map(), pb = b.position_m.map(), pc = c.position_m.map();
  // The middle sample against the curve through the outer two at constant acceleration (the
  // model's, at the chord velocity): p(t_b) = chord - a h1 h2 / 2.
  Vec6 mid;
  mid << pb, (pc - pa) / T;
  const Vec3 acc = deriv(mid).tail<3>();
  const Vec3 r = pb - ((h2 * pa + h1 * pc) / T - 0.5 * h1 * h2 * acc);
  const double sa = sigma_of(a), sb = sigma_of(b), sc = sigma_of(c);
  const double q = 0.5 * params_.process_accel_sigma * h1 * h2;
  const double wa = h2 / T, wc = h1 / T;  // weights of the outer samples in the chord
  const double var = sb * sb + wa * wa * sa * sa + wc * wc * sc * sc + q * q;
  if (!(r.squaredNorm() / var <= params_.gate_chi2)) return false;
  if (!face.present) return true;
  // Near the face an impact between the samples could hide in the noise: wait until the ball
  // is clear of it by the distance it covers toward the face over the triple (conservative:
  // one gap would do in theory, but lets a fresh track start half a metre per second off).
  const double u1 = ((pb - pa) / h1 - face.v_mps).dot(face.n);
  const double u2 = ((pc - pb) / h2 - face.v_mps).dot(face.n);
  const double near_m = std::max(std::abs(u1), std::abs(u2)) * T + kNearFaceMargin_m;
  for (const hal::BallObservation& z : s.z) {
    const Vec3 rel =
        z.position_m.map() - face.point_m - face.v_mps * hal::to_seconds(z.capture_stamp_ns - now);
    const double d = rel.dot(face.n) - ball_radius_m();
    const Vec3 lateral = rel - rel.dot(face.n) * face.n;
    if (std::abs(d) < near_m && lateral.norm() <= face.reach_m) return false;
  }
  return true;
}

void BallEstimator::start_track(const Samples& s) noexcept {
  // The velocity at c of the constant-acceleration curve through a and c (the widest baseline);
  // its covariance follows from the two measurement noises.
  const hal::BallObservation& a = s.z[0];
  const hal::BallObservation& c = s.z[2];
  const double T = hal::to_seconds(c.capture_stamp_ns - a.capture_stamp_ns);
  const double Ra = sigma_of(a) * sigma_of(a);
  const double Rc = sigma_of(c) * sigma_of(c);
  const Vec3 v_mid = (c.position_m.map() - a.position_m.map()) / T;
  Vec6 mid;
  mid << c.position_m.map(), v_mid;
  x_.head<3>() = c.position_m.map();
  x_.tail<3>() = v_mid + 0.5 * T * deriv(mid).tail<3>();
  if (gap_s_ <= 0.0) gap_s_ = 0.5 * T;
  const double q = process_noise_density();
  P_.setZero();
  P_.topLeftCorner<3, 3>().diagonal().setConstant(Rc);
  P_.topRightCorner<3, 3>().diagonal().setConstant(Rc / T);
  P_.bottomLeftCorner<3, 3>().diagonal().setConstant(Rc / T);
  P_.bottomRightCorner<3, 3>().diagonal().setConstant((Ra + Rc) / (T * T) + q * T);
  t_ = c.capture_stamp_ns;
  ahead_valid_ = false;
  if (started_before_) ++counters_.reinitialisations;
  started_before_ = true;
  tracking_ = true;
  lost_ = false;
  reacquiring_ = false;
  candidates_.n = 0;
  consecutive_rejections_ = 0;
}

void BallEstimator::try_start(const Face& face, hal::Nanos now) noexcept {
  if (candidates_.n < Samples::kMax) return;
  if (free_flight(candidates_, face, now)) {
    start_track(candidates_);
  } else {
    candidates_.drop_oldest();
  }
}

unsigned BallEstimator::breaks(const hal::BallObservation& z, hal::Nanos now) const noexcept {
  unsigned why = 0;
  if (z.capture_stamp_ns > now) why |= kFuture;
  if (!have_last_) return why;
  if (z.capture_stamp_ns < last_stamp_) why |= kOlder;
  const std::uint32_t behind = last_seq_ - z.seq;  // modulo 2^32: seq may wrap
  if (behind != 0 && behind < 0x80000000U && (z.seq < kSeqNearZero || behind > kSeqFarBack)) {
    why |= kSeqRestart;
  }
  return why;
}

bool BallEstimator::chain(const hal::BallObservation& z, unsigned why, const Face& face,
                          hal::Nanos now) noexcept {
  const hal::BallObservation* prev = restart_.n > 0 ? &restart_.z[restart_.n - 1] : nullptr;
  const bool consistent =
      prev != nullptr && why == restart_why_ && z.capture_stamp_ns > prev->capture_stamp_ns &&
      z.capture_stamp_ns - prev->capture_stamp_ns <= hal::to_nanos(params_.lost_after_s) &&
      z.seq - prev->seq - 1U < kSeqFarBack;  // seq increasing
  if (!consistent) {
    restart_.n = 0;
    restart_count_ = 0;
    restart_why_ = why;
  }
  if (restart_.n == Samples::kMax) restart_.drop_oldest();
  restart_.z[restart_.n++] = z;
  ++restart_count_;
  const int needed = (why & kSeqRestart) != 0U ? 2 : std::max(params_.restart_after_regressions, 2);
  if (restart_count_ < needed) return false;

  // Confirmed: the stream restarted. If its stamps are implausible for `now`, move them (and
  // every later one) so the newest is as old as the tracker's latency has been.
  ++counters_.track_restarts;
  const double age_s = hal::to_seconds(now - z.capture_stamp_ns);
  const bool stepped = have_age_ ? std::abs(age_s - age_s_) > kLatencyStepTolerance_s
                                 : age_s < 0.0 || age_s > params_.lost_after_s;
  if (stepped) {
    const hal::Nanos shift = now - hal::to_nanos(have_age_ ? age_s_ : 0.0) - z.capture_stamp_ns;
    stamp_offset_ns_ += shift;
    for (int i = 0; i < restart_.n; ++i) restart_.z[i].capture_stamp_ns += shift;
  }
  tracking_ = false;
  lost_ = false;
  ahead_valid_ = false;
  consecutive_rejections_ = 0;
  cancel_learning();  // its stamps may be on the old time base
  reacquiring_ = true;
  reacquiring_since_ = now;
  candidates_.n = 0;
  const hal::Nanos max_gap = hal::to_nanos(params_.init_max_gap_s);
  for (int i = 0; i < restart_.n; ++i) candidates_.push(restart_.z[i], max_gap);
  const hal::BallObservation newest = restart_.z[restart_.n - 1];
  restart_.n = 0;
  restart_count_ = 0;
  have_age_ = false;  // the new stream's latency is learned afresh
  accept(newest, now);
  try_start(face, now);
  return true;
}

void BallEstimator::fuse(const hal::BallObservation& raw, const Face& face,
                         hal::Nanos now) noexcept {
  if (!valid(raw)) {
    ++counters_.rejected_non_finite;
    return;
  }
  hal::BallObservation z = raw;
  z.capture_stamp_ns += stamp_offset_ns_;
  if (const unsigned why = breaks(z, now); why != 0U) {
    if (chain(z, why, face, now)) {
      ++counters_.accepted;
    } else {
      ++counters_.rejected_out_of_order;
    }
    return;
  }
  if (have_last_ && (z.capture_stamp_ns == last_stamp_ || z.seq == last_seq_)) {
    ++counters_.rejected_duplicate;
    return;
  }
  restart_.n = 0;  // the stream goes on: whatever discontinuity was seen was a lone one
  restart_count_ = 0;
  const hal::Nanos max_gap = hal::to_nanos(params_.init_max_gap_s);
  if (lost_) {  // whatever the filter coasted to is stale: start afresh
    tracking_ = false;
    lost_ = false;
    candidates_.n = 0;
    cancel_learning();
  }
  if (!tracking_) {
    ++counters_.accepted;
    accept(z, now);
    candidates_.push(z, max_gap);
    try_start(face, now);
    return;
  }

  Vec6 x = x_;
  Mat6 P = P_;
  Contacts contacts;
  predict(x, P, t_, z.capture_stamp_ns, face, now, contacts);
  const Vec3 y = z.position_m.map() - x.head<3>();  // innovation
  const Mat3 R = sigma_of(z) * sigma_of(z) * Mat3::Identity();
  const Mat3 S = P.topLeftCorner<3, 3>() + R;
  const Eigen::LLT<Mat3> S_llt(S);
  const double d2 = y.dot(S_llt.solve(y));  // squared Mahalanobis distance
  if (!(d2 <= params_.gate_chi2)) {
    ++counters_.rejected_outlier;
    candidates_.push(z, max_gap);
    if (++consecutive_rejections_ >= params_.reinit_after_rejections) {
      // The ball really is elsewhere (or another ball is tracked): restart from the outliers.
      // Same stream, same flight: the flight's samples stay (they are the ball's).
      tracking_ = false;
      accept(z, now);
      try_start(face, now);
    }
    return;
  }

  // Kalman update, H = [I 0]; Joseph form keeps P symmetric positive definite.
  const Mat6x3 K = S_llt.solve(P.topRows<3>()).transpose();
  x += K * y;
  Mat6 I_KH = Mat6::Identity();
  I_KH.leftCols<3>() -= K;
  P = I_KH * P * I_KH.transpose() + K * R * K.transpose();
  if (!x.allFinite() || !P.allFinite()) {  // must never happen; start over from this sample
    tracking_ = false;
    drag_.drop();
    radius_.cancel();
    candidates_.n = 0;
    candidates_.push(z, max_gap);
  } else {
    const double gap_s = hal::to_seconds(z.capture_stamp_ns - t_);
    gap_s_ += kGapSmoothing * (std::min(gap_s, 2.0 * gap_s_) - gap_s_);  // dropouts barely count
    x_ = x;
    P_ = P;
    t_ = z.capture_stamp_ns;
    ahead_valid_ = false;
    note_impacts(contacts);
    restitution_.on_fused(t_, x_, params_.gravity_mps2, drag_per_m());
    drag_.on_fused(t_, x_, z.position_m.map().z(), sigma_of(z), params_.gravity_mps2);
    radius_.on_fused(t_, z.position_m.map(), sigma_of(z), params_.gravity_mps2, drag_per_m());
    consecutive_rejections_ = 0;
    candidates_.n = 0;
  }
  ++counters_.accepted;
  accept(z, now);
}

EstimatorHealth BallEstimator::health(hal::Nanos now) const noexcept {
  if (restart_count_ >= 2) return EstimatorHealth::kReacquiring;
  if (!tracking_) {
    const bool recent = now - reacquiring_since_ <= hal::to_nanos(params_.lost_after_s);
    return reacquiring_ && recent ? EstimatorHealth::kReacquiring : EstimatorHealth::kNoTrack;
  }
  // Ages count from the cycle an observation was accepted in, so the tracker's latency is
  // not mistaken for missing samples.
  const double age_s = hal::to_seconds(now - last_accept_now_);
  if (age_s > params_.lost_after_s) return EstimatorHealth::kLost;
  if (age_s > kGapsBeforeCoasting * gap_s_) return EstimatorHealth::kCoasting;
  return EstimatorHealth::kTracking;
}

void BallEstimator::update(std::span<const hal::BallObservation> observations,
                           const PaddleState& paddle, hal::Nanos now, BallEstimate& out) noexcept {
  impact_this_cycle_ = false;
  const Vec3 n = paddle.normal.normalized();
  const Face face{paddle.position_m + paddle.half_thickness_m * n, n, paddle.velocity_mps,
                  paddle.radius_m + ball_radius_m(), paddle.radius_m > 0.0 && n.norm() > 0.5};
  if (face.present) radius_.on_paddle(now, face.point_m, face.n, face.v_mps);

  // Visit the batch in (capture_stamp_ns, index) order without sorting a copy.
  const std::size_t count = observations.size();
  std::size_t prev = count;
  for (std::size_t k = 0; k < count; ++k) {
    std::size_t best = count;
    for (std::size_t i = 0; i < count; ++i) {
      const hal::Nanos ti = observations[i].capture_stamp_ns;
      const bool after_prev = prev == count || ti > observations[prev].capture_stamp_ns ||
                              (ti == observations[prev].capture_stamp_ns && i > prev);
      const bool before_best = best == count || ti < observations[best].capture_stamp_ns;
      if (after_prev && before_best) best = i;
    }
    fuse(observations[best], face, now);
    prev = best;
  }

  const EstimatorHealth h = health(now);
  out.stamp = now;
  out.health = h;
  out.last_observation_stamp = last_stamp_;
  out.restitution = restitution();
  if (!tracking_) {
    const bool have = candidates_.n > 0;
    const hal::BallObservation& latest = candidates_.z[have ? candidates_.n - 1 : 0];
    out.position_m = have ? Vec3(latest.position_m.map()) : Vec3::Zero();
    out.velocity_mps.setZero();
    out.position_sigma_m = have ? sigma_of(latest) : kInf;
    out.velocity_sigma_mps = kInf;
    out.impact_since_last_cycle = false;
    return;
  }

  if (!ahead_valid_ || now < t_ahead_) {
    x_ahead_ = x_;
    P_ahead_ = P_;
    t_ahead_ = t_;
  }
  Contacts contacts;
  if (now > t_ahead_) {
    predict(x_ahead_, P_ahead_, t_ahead_, now, face, now, contacts);
    t_ahead_ = now;
  }
  ahead_valid_ = true;
  note_impacts(contacts);
  lost_ = h == EstimatorHealth::kLost;  // the next observation starts a new track
  const Vec6& x = x_ahead_;
  const Mat6& P = P_ahead_;
  out.position_m = x.head<3>();
  out.velocity_mps = x.tail<3>();
  out.position_sigma_m = sqrt_largest_eigenvalue(P.topLeftCorner<3, 3>());
  out.velocity_sigma_mps = sqrt_largest_eigenvalue(P.bottomRightCorner<3, 3>());
  out.impact_since_last_cycle = impact_this_cycle_;
}

}  // namespace juggler::core
