#pragma once
// Ball state estimator: a Kalman filter on [p, v] with gravity and quadratic air drag, fed by the
// tracker's timestamped positions, latency compensated to the cycle time, and predicting paddle
// impacts (the velocity jump) instead of letting the filter smear them. How a track starts, how
// tracker restarts and clock steps are recognised, and what the ball's restitution, drag and
// radius learners (learners.hpp) measure online: docs/estimator.md.
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/core/learners.hpp"
#include "juggler/core/params.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/hal/fields.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::core {

enum class EstimatorHealth : std::uint8_t {
  kNoTrack,   ///< no velocity yet: fewer than two observations since reset, loss or a restart
  kTracking,  ///< observations arriving at about the tracker's rate
  kCoasting,  ///< none accepted for more than 3 nominal gaps: running on the model alone
  kLost,      ///< none accepted for `lost_after_s`: still predicting, but do not trust it
  /// The tracker restarted or its clock stepped: a restart is being confirmed (the old track is
  /// about to be dropped) or the new track has not started yet. Do not trust the estimate.
  kReacquiring,
};
inline constexpr std::size_t kEstimatorHealthKinds =
    static_cast<std::size_t>(EstimatorHealth::kReacquiring) + 1;
/// The health's name as telemetry writes it: NO_TRACK, TRACKING, COASTING, LOST, REACQUIRING.
[[nodiscard]] const char* to_string(EstimatorHealth h) noexcept;

/// Where the paddle is at the cycle time `now`, world (robot base) frame. The estimator
/// extrapolates it linearly in time (`position_m + velocity_mps * (t - now)`).
/// `radius_m <= 0` means no paddle: no impacts are predicted.
struct PaddleState {
  Vec3 position_m = Vec3::Zero();  ///< centre of the paddle's mid-plane (m)
  Vec3 normal = Vec3::UnitZ();     ///< striking-face normal (unit)
  Vec3 velocity_mps = Vec3::Zero();
  double radius_m = 0.0;
  double half_thickness_m = 0.0;  ///< the face is this far from `position_m` along `normal`
};

/// The ball at the cycle time, world frame.
struct BallEstimate {
  hal::Nanos stamp = 0;  ///< the time the estimate is for (the `now` passed to update)
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  double position_sigma_m = 0.0;    ///< sqrt of the largest eigenvalue of the position covariance
  double velocity_sigma_mps = 0.0;  ///< same for velocity; infinite while there is no track
  EstimatorHealth health = EstimatorHealth::kNoTrack;
  hal::Nanos last_observation_stamp = 0;  ///< capture stamp of the last accepted observation
  bool impact_since_last_cycle = false;   ///< this estimate includes a newly predicted impact
  double restitution = 0.0;  ///< the restitution in use (online estimate or prior, see below)
};

/// Every observation passed to `update` lands in exactly one of the first five counters.
struct EstimatorCounters {
  /// Fused, or taken as a track's first sample (the outliers a re-initialisation starts from
  /// stay counted as outliers).
  std::uint32_t accepted = 0;
  std::uint32_t rejected_outlier = 0;  ///< failed the Mahalanobis gate (`gate_chi2`)
  /// Older than the last accepted, after `now`, or its seq jumped back (see the file comment);
  /// the samples of a restart chain stay counted here, except the one that confirms the restart.
  std::uint32_t rejected_out_of_order = 0;
  std::uint32_t rejected_duplicate = 0;   ///< same stamp or same seq as the last accepted
  std::uint32_t rejected_non_finite = 0;  ///< non-finite position or sigma, or sigma < 0
  std::uint32_t impacts = 0;  ///< paddle impacts predicted, each counted once when first seen
  /// Tracks started after the first: after `reinit_after_rejections` consecutive outliers
  /// (from the latest of them), with fresh samples after the track was lost, or after a track
  /// restart.
  std::uint32_t reinitialisations = 0;
  /// Tracker restarts or clock steps detected (a confirmed restart chain, see the file comment).
  std::uint32_t track_restarts = 0;
};

/// The fields the run summary reports (`estimator_*`), as `f(name, value)`; not for the loop.
/// The duplicate and non-finite rejections are diagnostics, not in it.
template <class F>
void for_each_field(const EstimatorCounters& c, F&& f) {
  hal::named_fields<
      "accepted rejected_outlier rejected_out_of_order impacts reinitialisations "
      "track_restarts">(f, c.accepted, c.rejected_outlier, c.rejected_out_of_order, c.impacts,
                        c.reinitialisations, c.track_restarts);
}

class BallEstimator {
 public:
  explicit BallEstimator(const EstimatorParams& params) noexcept;

  /// Forgets the track (health kNoTrack) and zeroes the counters.
  void reset() noexcept;

  /// Fuses `observations` in capture-stamp order (the batch may arrive in any order; each is
  /// fused only if it is newer than the last accepted one), then writes to `out` the estimate
  /// predicted to `now`. The prediction to `now` leaves the filter at the last observation's
  /// time. `paddle` is the paddle at `now`. Control thread; no allocation, no clock, O(n^2) in
  /// the batch size (a handful). Once per flight, in the cycle that fuses the first sample past
  /// the next contact, the drag fit adds two passes over the flight's samples (measured about
  /// 14 us for a 0.5 s flight at 100 Hz, against under 2 us for an ordinary cycle).
  void update(std::span<const hal::BallObservation> observations, const PaddleState& paddle,
              hal::Nanos now, BallEstimate& out) noexcept;

  [[nodiscard]] const EstimatorCounters& counters() const noexcept { return counters_; }
  /// The restitution the impact map uses now (the prior while offline or unmeasured).
  [[nodiscard]] double restitution() const noexcept { return restitution_.estimate().value; }
  [[nodiscard]] const RestitutionEstimate& restitution_estimate() const noexcept {
    return restitution_.estimate();
  }
  [[nodiscard]] const RestitutionLearner& restitution_learner() const noexcept {
    return restitution_;
  }
  /// The drag k (1/m) the flight model uses now (the prior while offline or unmeasured).
  [[nodiscard]] double drag_per_m() const noexcept { return drag_.estimate().value_per_m; }
  [[nodiscard]] const DragEstimate& drag_estimate() const noexcept { return drag_.estimate(); }
  [[nodiscard]] const DragLearner& drag_learner() const noexcept { return drag_; }
  /// The ball radius (m) the impact prediction and the law use now: the ball centre's height
  /// above the paddle face at contact (the prior while offline or unmeasured).
  [[nodiscard]] double ball_radius_m() const noexcept { return radius_.estimate().value_m; }
  [[nodiscard]] const RadiusEstimate& radius_estimate() const noexcept {
    return radius_.estimate();
  }
  [[nodiscard]] const RadiusLearner& radius_learner() const noexcept { return radius_; }

 private:
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  /// The paddle face as a plane moving linearly; times in seconds relative to `now`.
  struct Face {
    Vec3 point_m;  // a point on the striking face at `now`
    Vec3 n;
    Vec3 v_mps;
    double reach_m;  // paddle radius plus ball radius
    bool present;
  };
  /// Contact times found during one prediction (bounded, which also ends any chatter).
  struct Contacts {
    static constexpr int kMax = 4;
    hal::Nanos t[kMax];
    Vec3 v_in_mps[kMax];  // ball velocity just before the contact
    Vec3 normal[kMax];    // the face normal and velocity the contact was predicted with
    Vec3 paddle_v_mps[kMax];
    int n = 0;
  };
  /// Up to three samples, oldest first, each gap at most `init_max_gap_s`.
  struct Samples {
    static constexpr int kMax = 3;
    hal::BallObservation z[kMax];
    int n = 0;
    void push(const hal::BallObservation& s, hal::Nanos max_gap_ns) noexcept;
    void drop_oldest() noexcept;
  };
  /// Why a sample is discontinuous with the accepted stream (bit set).
  enum Break : unsigned { kOlder = 1U, kFuture = 2U, kSeqRestart = 4U };

  void fuse(const hal::BallObservation& z, const Face& face, hal::Nanos now) noexcept;
  /// Returns the Break bits of `z` (stamp already on the estimator's time base); 0 = continuous.
  [[nodiscard]] unsigned breaks(const hal::BallObservation& z, hal::Nanos now) const noexcept;
  /// Adds a discontinuous sample to the restart chain; true if it confirmed a restart (then the
  /// track is re-initialised from the chain and `z` is accepted).
  bool chain(const hal::BallObservation& z, unsigned why, const Face& face,
             hal::Nanos now) noexcept;
  /// Starts a track if the three candidate samples allow it (see the file comment).
  void try_start(const Face& face, hal::Nanos now) noexcept;
  [[nodiscard]] bool free_flight(const Samples& s, const Face& face, hal::Nanos now) const noexcept;
  void start_track(const Samples& s) noexcept;
  void accept(const hal::BallObservation& z, hal::Nanos now) noexcept;
  void note_impacts(const Contacts& c) noexcept;
  /// The track was lost or restarted: what the learners were measuring is not measured.
  void cancel_learning() noexcept;
  void predict(Vec6& x, Mat6& P, hal::Nanos t0, hal::Nanos t1, const Face& face, hal::Nanos now,
               Contacts& contacts) const noexcept;
  [[nodiscard]] Vec6 rk4(const Vec6& x, double h_s) const noexcept;
  [[nodiscard]] Vec6 deriv(const Vec6& x) const noexcept;
  void propagate_covariance(Mat6& P, const Vec6& x, double h_s) const noexcept;
  [[nodiscard]] double process_noise_density() const noexcept;
  [[nodiscard]] double sigma_of(const hal::BallObservation& z) const noexcept;
  [[nodiscard]] EstimatorHealth health(hal::Nanos now) const noexcept;

  EstimatorParams params_;
  EstimatorCounters counters_{};

  // The filter: state [p, v] and covariance at time t_ (the last fused capture stamp).
  bool tracking_ = false;
  bool lost_ = false;
  bool started_before_ = false;
  Vec6 x_ = Vec6::Zero();
  Mat6 P_ = Mat6::Identity();
  hal::Nanos t_ = 0;

  // The prediction to the previous `now`, carried on while no observation changes the filter,
  // so a cycle predicts over one cycle, not over all the time since the last observation.
  bool ahead_valid_ = false;
  Vec6 x_ahead_ = Vec6::Zero();
  Mat6 P_ahead_ = Mat6::Identity();
  hal::Nanos t_ahead_ = 0;

  // The last accepted observation, for ordering and duplicate checks and for health.
  bool have_last_ = false;
  hal::Nanos last_stamp_ = 0;
  std::uint32_t last_seq_ = 0;
  hal::Nanos last_accept_now_ = 0;  // cycle time at which it was accepted
  double gap_s_ = 0.0;              // nominal time between observations, smoothed
  bool have_age_ = false;
  double age_s_ = 0.0;  // capture-to-acceptance age of accepted samples (tracker latency), smoothed

  // Samples not in the filter: a new track's first ones, or the latest consecutive outliers.
  Samples candidates_;
  int consecutive_rejections_ = 0;

  // Restart detection: consecutive consistent discontinuous samples (the latest three), and the
  // offset that maps the tracker's stamps onto the time base of `now` after a clock step.
  Samples restart_;
  int restart_count_ = 0;
  unsigned restart_why_ = 0;
  hal::Nanos stamp_offset_ns_ = 0;
  bool reacquiring_ = false;
  hal::Nanos reacquiring_since_ = 0;

  bool have_reported_impact_ = false;
  hal::Nanos reported_impact_ = 0;  // contact time of the latest impact reported
  bool impact_this_cycle_ = false;

  // What is learned about the ball online (learners.hpp).
  RestitutionLearner restitution_;
  DragLearner drag_;
  RadiusLearner radius_;
};

}  // namespace juggler::core
