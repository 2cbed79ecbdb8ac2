#pragma once
// The juggle law of Beveridge & Shubert, "Robotic Juggling" (MIT 6.881): each equation a small pure
// function named after the paper, and `paddle_twist`, which composes them into the paddle's 5-D
// task velocity. The paper's frame: robot base, z up; the paddle frame coincides with it at home.
#include <Eigen/Core>

#include "juggler/core/params.hpp"
#include "juggler/core/reach.hpp"
#include "juggler/core/robot_model.hpp"

namespace juggler::core {

using Vec2 = Eigen::Vector2d;
using Vec5 = Eigen::Matrix<double, 5, 1>;

namespace law {

/// sign(x) with sign(0) = 0, as the paper's sign().
[[nodiscard]] double sgn(double x) noexcept;

/// Eq. (1), xy: the first-order mirror v_xy = Kp (p_B - p_P) + Kv (v_B - v_P).
[[nodiscard]] Vec2 eq1_xy(double Kp, double Kv, const Vec2& p_ball, const Vec2& p_paddle,
                          const Vec2& v_ball, const Vec2& v_paddle) noexcept;

/// Eq. (1), xy, solved for v_P = v_xy: the fixed point (Kp (p_B - p_P) + Kv v_B) / (1 + Kv).
/// Used when v_P is the command being computed rather than a measurement (see docs/tuning.md).
[[nodiscard]] Vec2 eq1_xy_implicit(double Kp, double Kv, const Vec2& p_ball, const Vec2& p_paddle,
                                   const Vec2& v_ball) noexcept;

/// Eq. (1), z: the logarithmic mirror vz = -l sign(vz_B) ln(|vz_B| + 1).
[[nodiscard]] double eq1_z(double l, double vz_ball) noexcept;

/// Eq. (2): bowl = c (1 - cos(p_B - center)), element-wise.
[[nodiscard]] Vec2 eq2_bowl(double c, const Vec2& offset) noexcept;

/// Eq. (3): [theta_y, theta_x] = arctan(bowl / (p_B - center)) * [-1, 1].
/// Returns (theta_x, theta_y) = (roll, pitch) targets; 0 on the axis (the limit of bowl/offset).
[[nodiscard]] Vec2 eq3_tilt_target(double c, const Vec2& offset) noexcept;

/// The z taper: max(1 - dx^2 - dy^2, 0), multiplied into vz.
[[nodiscard]] double z_taper(const Vec2& offset) noexcept;

/// The cap: sign(v) min(|v|, s).
[[nodiscard]] double z_cap(double vz, double s) noexcept;

/// Algorithm 1's multiplier alpha = r / (m |v_B| + 1), element-wise (x, y).
[[nodiscard]] Vec2 alpha(double r, double m, const Vec2& v_ball) noexcept;

/// Algorithm 1 (LimitAccel): scales the tilt target of an axis by that axis' alpha when the ball
/// moves toward the centre along it. `theta` is (theta_x, theta_y); theta_y belongs to the x axis.
[[nodiscard]] Vec2 limit_accel(const Vec2& theta, const Vec2& offset, const Vec2& v_ball, double r,
                               double m) noexcept;

/// The proportional tilt-rate control omega = K_theta (theta_des - theta), (x, y) components.
[[nodiscard]] Vec2 tilt_rate(double K_theta, const Vec2& theta_des, const Vec2& theta) noexcept;

/// Where and when a falling ball crosses the height `z_hit_m`, without drag: the time t > 0 with
/// z + vz t - g t^2 / 2 = z_hit, and the xy point reached by then at constant xy velocity.
struct Landing {
  Vec2 point_m = Vec2::Zero();
  double time_s = 0.0;  ///< 0: the ball is not above z_hit
};
[[nodiscard]] Landing landing(const Vec3& p_ball, const Vec3& v_ball, double z_hit_m,
                              double gravity_mps2) noexcept;

/// The intercept (`kRegulated`, docs/tuning.md section 4): the xy velocity that brings the paddle
/// to the landing point in the time to go, `miss / max(t, t_min)`, and its weight in the command,
/// 0 for a predicted miss up to `radius_m`, rising to 1 at twice that.
struct Intercept {
  Vec2 velocity_mps = Vec2::Zero();
  double weight = 0.0;
};
[[nodiscard]] Intercept intercept(const Landing& land, const Vec2& p_paddle, double radius_m,
                                  double min_time_s) noexcept;

/// Where the paddle centre aims for a ball landing at `landing_m` (xy, base frame) when the
/// centre may go at most `reach_m` from the base axis: the landing point itself inside
/// `reach_m`; beyond it, the point `rim_offset_m` short of it toward the base axis, pulled in to
/// `reach_m` if still beyond, so the ball lands off-centre on the paddle's outer part.
[[nodiscard]] Vec2 reach_aim(const Vec2& landing_m, double reach_m, double rim_offset_m) noexcept;

/// The (roll, pitch) that sends a ball landing at `landing_m` back to `center`: the normal
/// tilted toward the axis by atan(u / (v_in + v_out)), u = |center - landing| g / (2 v_out) the
/// horizontal speed that covers the distance in the flight to the apex and back, the ball
/// arriving at `v_in` and leaving at `v_out` along the normal (frictionless, small tilt).
[[nodiscard]] Vec2 return_tilt(const Vec2& landing_m, const Vec2& center, double v_in, double v_out,
                               double gravity_mps2) noexcept;

/// Caps the outward radial part of the paddle's xy velocity `v_xy` at the paddle's xy position
/// `p_paddle` so its centre settles at `reach_m` from the base axis, never beyond:
/// v_radial <= kReachGain (reach_m - |p_paddle|) (pulls it back in when it is outside).
inline constexpr double kReachGain = 10.0;  // 1/s
[[nodiscard]] Vec2 reach_guard(const Vec2& v_xy, const Vec2& p_paddle, double reach_m) noexcept;

/// The shortest time (s) in which a tilt `deviation_rad` off its target and turning at
/// `rate_rad_s` comes to rest on the target with |tilt acceleration| <= `accel_rad_s2` (> 0).
[[nodiscard]] double rest_time(double deviation_rad, double rate_rad_s,
                               double accel_rad_s2) noexcept;

/// The tilt lever (docs/posture.md), one tilt axis: the rate (rad/s) of the tilt reference's
/// offset for the next period `dt_s` when the offset is `deviation_rad`, turning at `rate_rad_s`,
/// the stroke would like `free_rate_rad_s`, and the ball meets the paddle in `time_to_go_s`: the
/// free rate, inside the acceleration window |rate - rate_rad_s| <= `accel_max_rad_s2` dt, and such
/// that from one period on the deviation can still come to rest on the target by the impact with
/// half that acceleration (the other half kept in reserve), |deviation| <= `max_deviation_rad`.
/// When the free rate is not, the nearest rate that is on the way to the window's braking edge;
/// from a state out of reach even so, the braking edge: the cap is never exceeded.
[[nodiscard]] double tilt_lever_rate(double deviation_rad, double rate_rad_s,
                                     double free_rate_rad_s, double time_to_go_s,
                                     double accel_max_rad_s2, double max_deviation_rad,
                                     double dt_s) noexcept;

/// The paddle's current (roll, pitch) = (theta_x, theta_y) from its face normal, independent of
/// the free rotation about the normal: n = Ry(theta_y) Rx(theta_x) z.
[[nodiscard]] Vec2 tilt_of_normal(const Vec3& normal) noexcept;

}  // namespace law

/// The tilt lever's plan (`LawParams::tilt_lever`): the offset of the paddle's tilt reference from
/// the law's target, (roll, pitch), and its rate. Zero without the lever.
struct TiltLever {
  Vec2 offset_rad = Vec2::Zero();
  Vec2 rate_rad_s = Vec2::Zero();
};

/// What the law sees each cycle.
struct LawInput {
  Vec3 ball_position_m;
  Vec3 ball_velocity_mps;
  Vec3 paddle_position_m;
  Vec3 paddle_normal;        ///< unit face normal, world frame
  Vec3 paddle_velocity_mps;  ///< measured (paper mode) linear velocity of the paddle centre
  double paddle_home_z_m;    ///< the paddle's height at the home pose
  PaddleReach reach{};       ///< the robot model's; the default reaches everywhere
  /// The tilt lever's plan as the last cycle left it (`PaddleTwist::tilt_lever`), and the control
  /// period (s) it steps by; no lever at period 0.
  TiltLever tilt_lever{};
  double period_s = 0.0;
};

/// The paddle's 5-D task velocity: linear (x, y, z) m/s and angular (x, y) rad/s, world frame.
struct PaddleTwist {
  Vec5 task = Vec5::Zero();
  Vec2 theta_des = Vec2::Zero();  ///< tilt target after Algorithm 1 (roll, pitch)
  double l_effective = 0.0;       ///< the mirror gain used this cycle
  /// The falling ball's predicted landing is beyond the centre's reach: met off-centre
  /// (reach-aware)
  bool rim_intercept = false;
  /// The intercept's weight this cycle (0 in the steady juggle, 1 for a ball falling far from
  /// the paddle): the executive's saturation step lets the joints share the acceleration then.
  double intercept_weight = 0.0;
  TiltLever tilt_lever{};  ///< the lever's plan one period on: the next cycle's input
};

/// The ball as the law's apex regulation models it (`LawMode::kRegulated` only).
struct BallModel {
  double gravity_mps2 = 9.81;
  double drag_per_m = 0.0;  ///< k in a = -k |v| v
  double restitution = 0.85;
  double radius_m = 0.02;
};

/// Composes the equations into the paddle command.
[[nodiscard]] PaddleTwist paddle_twist(const LawParams& p, const LawInput& in,
                                       const BallModel& ball) noexcept;

/// Launch speed that carries a ball to `height_m` above the launch point against gravity and
/// quadratic drag a = -k |v| v.
[[nodiscard]] double launch_speed_for_apex(double height_m, double gravity_mps2,
                                           double drag_per_m) noexcept;

}  // namespace juggler::core
