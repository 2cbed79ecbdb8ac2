#pragma once
// Tuning parameters of the control core, filled from the config (keys in README.md).
#include <Eigen/Core>

#include <cstdint>

namespace juggler::core {

/// Which z law the juggle law runs.
enum class LawMode : std::uint8_t {
  kPaper,      ///< the paper's equations exactly (eq. 1-3, taper, cap, Algorithm 1)
  kRegulated,  ///< the paper's equations plus apex regulation, height hold, lateral damping
};

/// The paper's constants (names as in the paper) and what `kRegulated` adds.
struct LawParams {
  LawMode mode = LawMode::kRegulated;
  double Kp = 5.0;                    ///< eq. (1) xy position gain (1/s)
  double Kv = 1.0;                    ///< eq. (1) xy velocity gain
  double l = 1.8;                     ///< eq. (1) z log-mirror gain (m/s)
  double s = 2.0;                     ///< cap on the paddle z speed (m/s)
  double c = 0.5;                     ///< eq. (2) bowl curvature
  double K_theta = 5.0;               ///< tilt-rate gain (1/s)
  double r = 0.5;                     ///< Algorithm 1 alpha numerator
  double m = 10.0;                    ///< Algorithm 1 alpha slope (s/m)
  Eigen::Vector2d center{0.88, 0.0};  ///< the juggling axis in the base frame (m)
  // --- kRegulated only ---
  double apex_height_m = 0.5;          ///< target ball apex above the paddle's home height (m)
  double Kz = 4.0;                     ///< paddle-height hold gain toward the home height (1/s)
  double K_tilt_v = 0.05;              ///< lateral-velocity term in the tilt target (rad s/m)
  double max_tilt_rad = 0.35;          ///< clamp on the tilt target
  bool intercept = true;               ///< steer the paddle to the falling ball's landing point
  double intercept_radius_m = 0.05;    ///< predicted miss where the intercept starts (full at 2x)
  double intercept_min_time_s = 0.05;  ///< floor on the intercept's time to go (s)
  /// Descent per unit of the intercept's speed toward the base (retreating is elbow-bound)
  double intercept_descent = 1.0;
  /// The lowest the law takes the paddle centre, above the surface the base stands on (m): the
  /// commanded downward speed is capped at kReachGain (z - floor), so the command settles there
  /// (the arm, saturated, may overshoot it: a bound on the command only; docs/tuning.md)
  double paddle_floor_m = 0.12;
  /// Reach-aware (docs/tuning.md section 4b): the paddle centre's commanded motion stays inside
  /// its reach from the base axis (the robot model's, `PaddleReach`), and a ball landing beyond it
  /// but within the rim's is met off-centre, the paddle tilted to send it back to the axis.
  bool reach_aware = true;
  double reach_margin_m = 0.02;  ///< the centre is held this far inside its reach (m)
  /// A ball landing beyond the centre's reach is aimed to land this far off-centre (m)
  double rim_offset_m = 0.1;
  /// The tilt lever (docs/posture.md): during the flight the tilt rate may follow the stroke's
  /// cheapest joint motion with the tilts free (the posture LP with the tilt acceleration capped
  /// at `tilt_lever_accel_max_rad_s2`), shaped so the paddle is back at its target tilt at the
  /// predicted impact, the tilt acceleration never above the cap. Off: the tilts held.
  bool tilt_lever = false;
  double tilt_lever_accel_max_rad_s2 = 2.0;
  /// The paddle's tilt rate about world (x, y) per m/s of vertical paddle speed along that
  /// motion ((rad/s) per (m/s)); computed by the config loader when `tilt_lever` is on.
  Eigen::Vector2d tilt_lever_rate_per_mps = Eigen::Vector2d::Zero();
  // --- both modes ---
  /// The law sees the ball estimate as it was at the last accepted camera frame, held until the
  /// next one (a zero-order hold, as the paper's 20 Hz ball state in Drake); false: the estimate
  /// predicted to every cycle.
  bool input_hold = false;
};

/// How the differential IK solves the task.
enum class IkMode : std::uint8_t {
  kDamped,  ///< damped least squares with a nullspace pull toward home (the default)
  /// J5^T (J5 J5^T)^-1: the plain pseudo-inverse of the paper's code, no damping, no nullspace
  /// term. Non-finite at a singularity (the executive then brakes and holds).
  kPseudoInverse,
};

/// Differential IK and joint limits.
struct IkParams {
  IkMode mode = IkMode::kDamped;
  double damping = 0.02;              ///< damped least squares lambda at full manipulability
  double damping_max = 0.2;           ///< lambda near a singularity
  double manipulability_min = 0.005;  ///< below this, damping ramps up to damping_max
  double K_null = 2.0;                ///< nullspace pull toward the home pose (1/s)
  /// The stroke synergy (docs/posture.md): the joint motion per m/s of vertical paddle speed, the
  /// rest of the task held, that gives the home posture its most vertical acceleration (the
  /// posture LP's optimum, computed by the config loader when `ik.stroke_synergy` is on). The
  /// damped IK moves the task's vertical part along it instead of along the minimum-norm
  /// solution, which meets the acceleration limits sooner. Zero: off.
  Eigen::Matrix<double, 7, 1> stroke_direction = Eigen::Matrix<double, 7, 1>::Zero();
  /// Saturation in the nullspace (docs/tuning.md, "the IK's saturation step"): a joint the solve
  /// drives out of what the limiter allows it this cycle (its velocity limit, the speed it can
  /// still brake from before its position band, its acceleration window) is held at that edge and
  /// its share of the task moves to the other joints, instead of the limiter scaling the whole
  /// command down for it. Damped mode only.
  bool saturation = true;
  /// While the law intercepts a ball falling far from the paddle, the saturation step also holds
  /// each joint to what its acceleration limit lets it reach within this horizon (s; at least one
  /// period): the weak joints' share moves to the strong ones. Per period it chatters (joints
  /// hop between the edges of one step's window); 20 ms is smooth (docs/tuning.md).
  double saturation_horizon_s = 0.02;
  /// While the law intercepts a ball landing more than kInterceptInwardM nearer the base than
  /// the paddle, the nullspace leans to the model's intercept posture at this gain (1/s) instead
  /// of home at K_null (damped mode; needs the model's intercept_q_rad; off: home always)
  bool intercept_posture = true;
  double intercept_K_null = 20.0;
  double position_margin_rad = 0.0349066;  ///< stay this far (2 deg) inside the position limits
  double velocity_scale = 0.95;            ///< use this fraction of each joint velocity limit
  double acceleration_scale = 1.0;         ///< use this fraction of each joint acceleration limit
};

/// Ball estimator (Kalman filter with gravity and quadratic drag).
struct EstimatorParams {
  double gravity_mps2 = 9.81;
  double drag_per_m = 0.0;  ///< k in a_drag = -k |v| v (1/m): the prior
  /// Estimate k online from the flights between impacts (see estimator.hpp) and use the estimate
  /// in the filter, the restitution measurement and the law's apex regulation; false:
  /// `drag_per_m` throughout.
  bool drag_online = true;
  int drag_window = 63;  ///< estimate from the last this many measured flights (1..127)
  /// A flight measured outside [min, max] (1/m) is rejected. One flight's k is noisy (0.02 to
  /// 0.15 /m, estimator.hpp), so the bounds are wide and the minimum below 0: bounds that cut
  /// into the noise would bias the estimate. The estimate in use is never below 0.
  double drag_min = -0.5;
  double drag_max = 1.0;
  double restitution = 0.85;  ///< ball-paddle restitution assumed at an impact (the prior)
  /// Estimate the restitution online from the bounces (see estimator.hpp) and use the estimate
  /// in the impact map and for the law's apex regulation; false: `restitution` throughout.
  bool restitution_online = true;
  int restitution_window = 9;    ///< median over the last this many measured bounces (1..31)
  double restitution_min = 0.3;  ///< a bounce measured outside [min, max] is rejected
  double restitution_max = 1.0;
  /// The ball's radius: the ball centre's height above the paddle face at contact, where the
  /// impact is predicted and the law's apex regulation starts the climb (the prior).
  double ball_radius_m = 0.02;
  /// Estimate the radius online from where each bounce's incoming and outgoing flights meet
  /// (learners.hpp) and use the estimate in the impact prediction and the law; false:
  /// `ball_radius_m` throughout.
  bool radius_online = true;
  int radius_window = 15;       ///< median over the last this many measured bounces (1..31)
  double radius_min_m = 0.005;  ///< a bounce measured outside [min, max] (m) is rejected
  double radius_max_m = 0.2;
  double process_accel_sigma = 0.5;    ///< white acceleration noise per sample gap (m/s^2)
  double min_sigma_m = 2e-4;           ///< floor on an observation's sigma
  double gate_chi2 = 16.27;            ///< Mahalanobis gate (3 dof, 99.9 %)
  double lost_after_s = 0.25;          ///< no accepted observation for this long: lost
  int reinit_after_rejections = 4;     ///< consecutive gated samples before a re-initialisation
  double impact_velocity_sigma = 0.2;  ///< velocity uncertainty added at a predicted impact (m/s)
  double init_max_gap_s = 0.06;  ///< longest gap between the three samples a track starts from
  /// Consecutive consistent samples older than the last accepted (or after `now`) that confirm a
  /// tracker restart or clock step (2 suffice when the seq restarted too).
  int restart_after_regressions = 3;
};

/// Which run the executive makes (`control.mode`, `juggler --mode`): a bring-up step or the juggle.
enum class RunMode : std::uint8_t {
  kJuggle,  ///< home, wait for the ball, juggle (the default)
  /// Command, every cycle, the robot's own commanded (interpolator) position of the first
  /// COMMANDING_ACTIVE state, held constant: no joint moves; the whole command path runs.
  kHold,
  /// Move to the model's home pose at `speed_override`, hold there, end once settled.
  kHome,
};

/// The run mode and what it needs (`control.*`, README).
struct ModeParams {
  RunMode mode = RunMode::kJuggle;
  /// Factor in (0, 1] on the limiter's (and the monitor's) velocity and acceleration limits, in
  /// every mode (the config defaults it to 0.1 for `home`, 1 otherwise).
  double speed_override = 1.0;
  /// `home` refuses a start farther than this from home on any joint (rad). No collision check.
  Eigen::Matrix<double, 7, 1> home_max_start_distance_rad =
      Eigen::Matrix<double, 7, 1>::Constant(0.6);
  /// `home` is at home when the command and the measured joints are this close, every joint.
  double home_tolerance_rad = 1e-3;
  double home_settle_s = 0.5;  ///< ... for this long: the run's goal is reached
};

/// Supervisor and homing.
struct SupervisorParams {
  double homing_speed_scale = 0.25;  ///< homing uses this fraction of each velocity limit
  double homing_tolerance_rad = 0.005;
  double ball_lost_timeout_s = 0.25;    ///< estimator lost this long in JUGGLING: BALL_LOST
  double hold_duration_s = 0.5;         ///< HOLD ramps to rest over this, then STOP
  double max_tracking_error_rad = 0.2;  ///< |q_measured - q_commanded| beyond this is a fault
  double arm_timeout_s = 0.05;          ///< no state for this long: fault
  /// Two states further apart than this (our clock and the robot's periods both): the robot held
  /// that long (our process, or the link, stalled): the state_gap fault, HOLD.
  double max_state_gap_s = 0.05;
  double end_settle_s = 0.2;   ///< an orderly end holds at rest this long before STOP
  double drop_height_m = 0.5;  ///< ball this far below the paddle's home height: dropped
  double drop_radius_m = 0.8;  ///< ball this far from the axis: dropped
};

}  // namespace juggler::core
