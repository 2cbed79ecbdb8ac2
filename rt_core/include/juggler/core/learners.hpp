#pragma once
// What the ball estimator learns about the ball online, each its own small type: the restitution
// (from each bounce) and the air drag (from each flight). The estimator's filter feeds them; they
// hand back an estimate the filter's flight model, the impact map and the law use. The algorithms
// and their numbers: docs/estimator.md ("Online restitution", "Online drag").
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
  struct Sample {
    double t_s;
    double z_m;
    double weight;  // 1 / sigma^2
  };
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

}  // namespace juggler::core
