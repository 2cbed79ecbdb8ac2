#pragma once
// What the ball estimator learns about the ball online, each its own small type: the restitution
// (from each bounce), the air drag (from each flight) and the radius (the contact height, from
// where each bounce's incoming and outgoing flights meet). The estimator's filter feeds them; they
// hand back an estimate the filter's flight model, the impact map and the law use. The algorithms
// and their numbers: docs/estimator.md ("Online restitution", "Online drag", "Online radius").
//
// Loop thread; noexcept, allocation-free, fixed storage.
#include <Eigen/Core>

#include <cstdint>

#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::core {

using BallState = Eigen::Matrix<double, 6, 1>;  ///< [p (m), v (m/s)], world frame

/// One RK4 step of free flight with quadratic drag, a = -g e_z - k |v| v, over `h_s` (negative:
/// backward). The one integrator of the ball's flight, shared by the filter and the learners.
[[nodiscard]] BallState flight_step(const BallState& x, double h_s, double gravity_mps2,
                                    double drag_per_m) noexcept;

/// One height measured in a flight: its time (s, relative to a reference the caller picks), the
/// height (m) and its weight (1 / sigma^2).
struct HeightSample {
  double t_s;
  double z_m;
  double weight;
};

/// A flight's heights fitted to free flight with drag, z'' = -g - k |v| v_z (the horizontal
/// speed held): the height and vertical speed at the anchor time, and k.
struct HeightFit {
  double z_m = 0.0;
  double vz_mps = 0.0;
  double k_per_m = 0.0;
  double k_variance = 0.0;  ///< (A^-1)_kk for the weights given; 0 when k is held
};

/// Weighted least squares of `samples` (chronological) to free flight with drag: `steps`
/// Gauss-Newton steps from `fit` (the initial height, vertical speed and k at `t_anchor_s`),
/// integrating from the anchor through the samples (RK4, at most 5 ms a step). The anchor is at
/// or after the last sample (`anchor_at_end`) or at or before the first. With `fit_k` false, k
/// stays `fit.k_per_m`. `residual_m` (n entries, or null) receives each sample's residual before
/// the last step. False for a singular fit or a non-finite result.
[[nodiscard]] bool fit_heights(const HeightSample* samples, int n, bool anchor_at_end,
                               double t_anchor_s, double horizontal_speed2, double gravity_mps2,
                               bool fit_k, int steps, HeightFit& fit, double* residual_m) noexcept;

/// The latest measurements of one quantity (at most `N`) and their median.
template <int N>
struct MedianWindow {
  double ring[N] = {};
  int count = 0;  ///< measurements in the ring (at most the window)
  int next = 0;   ///< where the next one goes
  void add(double value, int window) noexcept;
  [[nodiscard]] double median() const noexcept;
};

/// An impact as the filter predicted it, in the cycle it was first seen.
struct PredictedImpact {
  hal::Nanos t = 0;                  ///< contact time (HAL clock)
  Vec3 v_in_mps = Vec3::Zero();      ///< ball velocity just before it
  Vec3 normal = Vec3::UnitZ();       ///< the paddle face's normal
  Vec3 paddle_v_mps = Vec3::Zero();  ///< the paddle's velocity
};

/// The online restitution estimate.
struct RestitutionEstimate {
  double value = 0.85;  ///< in use: the prior, or the median of the latest measurements
  double last = 0.0;    ///< the latest accepted measurement (0 before the first)
  bool online = false;  ///< `value` comes from measurements (else it is the prior)
};

struct RestitutionCounters {
  std::uint32_t measured = 0;  ///< bounces whose restitution entered the estimate
  std::uint32_t rejected = 0;  ///< measured outside [restitution_min, restitution_max]
};

/// The fields the run summary reports (`estimator_restitution_*`), as `f(name, value)`.
template <class F>
void for_each_field(const RestitutionCounters& c, F&& f) {
  hal::named_fields<"measured rejected">(f, c.measured, c.rejected);
}

/// Each predicted impact is one measurement of the ball's restitution along the paddle normal,
/// relative to the paddle; the estimate is the prior until 3 are measured, then the median of the
/// last `restitution_window`.
class RestitutionLearner {
 public:
  static constexpr int kMaxWindow = 31;
  explicit RestitutionLearner(const EstimatorParams& params) noexcept;

  /// A new impact: it replaces a bounce still unmeasured (that one ended before its apex).
  void on_impact(const PredictedImpact& impact) noexcept;
  /// After the filter fused a sample: its state `x` at time `t`; the flight model (`gravity`,
  /// `drag_per_m`) integrates the fitted flight back to the contact once past its apex.
  void on_fused(hal::Nanos t, const BallState& x, double gravity_mps2, double drag_per_m) noexcept;
  /// The track was lost or restarted: the bounce being measured is forgotten.
  void cancel() noexcept { pending_ = false; }

  [[nodiscard]] const RestitutionEstimate& estimate() const noexcept { return estimate_; }
  [[nodiscard]] const RestitutionCounters& counters() const noexcept { return counters_; }

 private:
  void add(double e) noexcept;

  EstimatorParams params_;
  bool pending_ = false;
  PredictedImpact bounce_;
  int samples_after_ = 0;
  RestitutionEstimate estimate_;
  RestitutionCounters counters_;
  MedianWindow<kMaxWindow> window_;
};

/// The online drag estimate.
struct DragEstimate {
  double value_per_m = 0.0;  ///< k in use (1/m): the prior, or the window's weighted mean (>= 0)
  double last_per_m = 0.0;   ///< the latest accepted measurement (0 before the first)
  bool online = false;       ///< `value_per_m` comes from measurements (else it is the prior)
};

struct DragCounters {
  std::uint32_t measured = 0;  ///< flights whose drag entered the estimate
  std::uint32_t rejected = 0;  ///< measured outside [drag_min, drag_max]
  /// Flights not measured: too few samples, too short, a singular fit, the track lost or restarted.
  std::uint32_t flights_skipped = 0;
};

/// The fields the run summary reports (`estimator_drag_*`), as `f(name, value)`.
template <class F>
void for_each_field(const DragCounters& c, F&& f) {
  hal::named_fields<"measured rejected flights_skipped">(f, c.measured, c.rejected,
                                                         c.flights_skipped);
}

/// Each flight between two predicted impacts is one measurement of k, fitted to the flight's
/// fused heights; the estimate is the prior until 3 flights are measured, then the
/// inverse-variance weighted mean of the window's flights near its median.
class DragLearner {
 public:
  static constexpr int kMaxWindow = 127;
  static constexpr int kMaxFlightSamples = 256;
  explicit DragLearner(const EstimatorParams& params) noexcept;

  /// A new impact at `t`: it ends the flight being collected and starts the next.
  void on_impact(hal::Nanos t) noexcept;
  /// After the filter fused a sample: the filter's state `x` at the sample's time `t`, the
  /// sample's height and its sigma. Ends the flight once the next contact is passed (the fit:
  /// about 14 us for a 0.5 s flight at 100 Hz, once per flight), keeps the sample if in flight.
  void on_fused(hal::Nanos t, const BallState& x, double z_m, double sigma_m,
                double gravity_mps2) noexcept;
  /// The track was lost or restarted: the flight being collected is not measured.
  void drop() noexcept;

  [[nodiscard]] const DragEstimate& estimate() const noexcept { return estimate_; }
  [[nodiscard]] const DragCounters& counters() const noexcept { return counters_; }

 private:
  using Sample = HeightSample;  // time relative to the flight's contact
  struct Flight {
    bool active = false;
    hal::Nanos t0 = 0;   // the contact that started it
    hal::Nanos end = 0;  // samples at or after this belong to the next flight
    int stride = 1;
    int phase = 0;
    int n = 0;
    Sample s[kMaxFlightSamples] = {};
    double anchor_t_s = 0.0;  // the filter's state at the flight's latest in-window sample
    BallState anchor = BallState::Zero();
  };
  void finish(double gravity_mps2) noexcept;
  [[nodiscard]] bool fit(double gravity_mps2, double& k_per_m, double& variance) const noexcept;

  EstimatorParams params_;
  Flight flight_;
  bool next_ = false;
  hal::Nanos next_t0_ = 0;
  DragEstimate estimate_;
  DragCounters counters_;
  MedianWindow<kMaxWindow> window_;
  double variance_[kMaxWindow] = {};  // each measurement's variance, indexed as window_
};

/// The paddle's striking face at one time (world frame), as the radius learner keeps it.
struct FaceSample {
  hal::Nanos t = 0;
  Vec3 point_m = Vec3::Zero();  ///< the face's centre
  Vec3 normal = Vec3::UnitZ();
  Vec3 v_mps = Vec3::Zero();
};

/// The online radius estimate: the ball centre's height above the paddle face at contact.
struct RadiusEstimate {
  double value_m = 0.02;  ///< in use: the prior, or the median of the latest measurements
  double last_m = 0.0;    ///< the latest accepted measurement (0 before the first)
  bool online = false;    ///< `value_m` comes from measurements (else it is the prior)
};

struct RadiusCounters {
  std::uint32_t measured = 0;  ///< bounces whose contact height entered the estimate
  std::uint32_t rejected = 0;  ///< measured outside [radius_min_m, radius_max_m]
  /// Bounces not measured: too few samples on a side, a singular fit, flights that do not meet
  /// near the predicted contact, no paddle state at the contact, the track lost or restarted.
  std::uint32_t bounces_skipped = 0;
};

/// The fields the run summary reports (`estimator_radius_*`), as `f(name, value)`.
template <class F>
void for_each_field(const RadiusCounters& c, F&& f) {
  hal::named_fields<"measured rejected bounces_skipped">(f, c.measured, c.rejected,
                                                         c.bounces_skipped);
}

/// Each predicted impact is one measurement of the contact height: the incoming flight's heights
/// (before the contact) and the outgoing flight's (after it) are each fitted to free flight with
/// drag, extrapolated to where they meet, and the meeting point's distance from the paddle face
/// there (the paddle's own state at that time, kept from the cycles around the contact) is the
/// ball centre's height above the face at contact: its radius. The estimate is the prior
/// (`ball_radius_m`) until 3 are measured, then the median of the last `radius_window`.
class RadiusLearner {
 public:
  static constexpr int kMaxWindow = RestitutionLearner::kMaxWindow;  // one MedianWindow<31>
  static constexpr int kMaxSamples = 256;  ///< fused samples kept (both flights of a bounce)
  static constexpr int kMaxSide = 48;      ///< samples fitted on each side of a contact, at most
  static constexpr int kFaces = 64;        ///< paddle states kept, at least 1 ms apart
  explicit RadiusLearner(const EstimatorParams& params) noexcept;

  /// The paddle face at the cycle time `now` (called once per cycle, before the samples).
  void on_paddle(hal::Nanos now, const Vec3& point_m, const Vec3& normal,
                 const Vec3& v_mps) noexcept;
  /// A new impact predicted at `t`: the bounce still unmeasured is measured with what it has.
  void on_impact(hal::Nanos t, double gravity_mps2, double drag_per_m) noexcept;
  /// After the filter fused a sample at `t`: its position and sigma. Measures the bounce once
  /// its outgoing flight has enough samples (12-42 us, once per bounce: docs/estimator.md).
  void on_fused(hal::Nanos t, const Vec3& p_m, double sigma_m, double gravity_mps2,
                double drag_per_m) noexcept;
  /// The track was lost or restarted: the bounce being measured and the samples are forgotten.
  void cancel() noexcept;

  [[nodiscard]] const RadiusEstimate& estimate() const noexcept { return estimate_; }
  [[nodiscard]] const RadiusCounters& counters() const noexcept { return counters_; }

 private:
  struct Sample {
    hal::Nanos t;
    Vec3 p_m;
    double weight;  // 1 / sigma^2
  };
  /// One side's samples, chronological, times relative to the contact.
  struct Side {
    HeightSample z[kMaxSide];
    Eigen::Vector2d xy_m[kMaxSide];
    int n = 0;
  };
  void measure(double gravity_mps2, double drag_per_m) noexcept;
  /// The contact height and time of the flights on either side of `t_c` (the samples within the
  /// contact margin of it left out); false if they cannot be fitted or do not meet near it.
  [[nodiscard]] bool contact_height(hal::Nanos t_c, double g, double k, double& height_m,
                                    hal::Nanos& t_meet) const noexcept;
  [[nodiscard]] bool collect(hal::Nanos t_c, bool incoming, Side& side) const noexcept;
  /// The side's flight at its anchor (its sample nearest the contact): false if it cannot be
  /// fitted. Samples more than 4 sigma off the first fit are left out of a second.
  [[nodiscard]] static bool fit_side(Side& side, bool incoming, double g, double k,
                                     BallState& anchor, double& t_anchor_s) noexcept;
  [[nodiscard]] bool face_at(hal::Nanos t, FaceSample& face) const noexcept;
  void add(double r) noexcept;

  EstimatorParams params_;
  Sample ring_[kMaxSamples] = {};
  int ring_n_ = 0;
  int ring_next_ = 0;
  FaceSample faces_[kFaces] = {};  // ring, the latest cycles
  int faces_n_ = 0;
  int faces_next_ = 0;
  bool pending_ = false;  // the latest contact's bounce is still to be measured
  bool have_contact_ = false;
  hal::Nanos contact_ = 0;      // the latest predicted contact
  bool have_previous_ = false;  // the contact before it (its incoming flight starts after it)
  hal::Nanos previous_ = 0;
  bool next_seen_ = false;  // the next contact, when it came before the measurement
  hal::Nanos next_ = 0;
  int outgoing_ = 0;                  // samples fused after the contact (and its margin)
  FaceSample snapshot_[kFaces] = {};  // the paddle around the contact, chronological
  int snapshot_n_ = 0;
  RadiusEstimate estimate_;
  RadiusCounters counters_;
  MedianWindow<kMaxWindow> window_;
};

}  // namespace juggler::core
