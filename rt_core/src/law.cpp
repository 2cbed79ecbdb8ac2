#include "juggler/core/law.hpp"

#include <algorithm>
#include <cmath>

namespace juggler::core {
namespace law {

double sgn(double x) noexcept { return static_cast<double>((x > 0.0) - (x < 0.0)); }

Vec2 eq1_xy(double Kp, double Kv, const Vec2& p_ball, const Vec2& p_paddle, const Vec2& v_ball,
            const Vec2& v_paddle) noexcept {
  return Kp * (p_ball - p_paddle) + Kv * (v_ball - v_paddle);
}

Vec2 eq1_xy_implicit(double Kp, double Kv, const Vec2& p_ball, const Vec2& p_paddle,
                     const Vec2& v_ball) noexcept {
  return (Kp * (p_ball - p_paddle) + Kv * v_ball) / (1.0 + Kv);
}

double eq1_z(double l, double vz_ball) noexcept {
  return -l * sgn(vz_ball) * std::log(std::abs(vz_ball) + 1.0);
}

Vec2 eq2_bowl(double c, const Vec2& offset) noexcept {
  return c * (Vec2::Ones() - offset.array().cos().matrix());
}

Vec2 eq3_tilt_target(double c, const Vec2& offset) noexcept {
  // bowl/offset = c (1 - cos d)/d = 2c sin^2(d/2)/d, which is finite and 0 at d = 0.
  Vec2 slope;
  for (int i = 0; i < 2; ++i) {
    const double d = offset[i];
    const double half = std::sin(0.5 * d);
    slope[i] = std::abs(d) < 1e-12 ? 0.0 : 2.0 * c * half * half / d;
  }
  const double theta_y = -std::atan(slope.x());  // an x offset pitches the paddle
  const double theta_x = std::atan(slope.y());   // a y offset rolls it
  return {theta_x, theta_y};
}

double z_taper(const Vec2& offset) noexcept { return std::max(1.0 - offset.squaredNorm(), 0.0); }

double z_cap(double vz, double s) noexcept { return sgn(vz) * std::min(std::abs(vz), s); }

Vec2 alpha(double r, double m, const Vec2& v_ball) noexcept {
  return (r / (m * v_ball.array().abs() + 1.0)).matrix();
}

Vec2 limit_accel(const Vec2& theta, const Vec2& offset, const Vec2& v_ball, double r,
                 double m) noexcept {
  const Vec2 a = alpha(r, m, v_ball);
  Vec2 out = theta;
  if (sgn(v_ball.x()) != sgn(offset.x())) out.y() = a.x() * theta.y();  // theta_y: the x axis
  if (sgn(v_ball.y()) != sgn(offset.y())) out.x() = a.y() * theta.x();  // theta_x: the y axis
  return out;
}

Vec2 tilt_rate(double K_theta, const Vec2& theta_des, const Vec2& theta) noexcept {
  return K_theta * (theta_des - theta);
}

double rest_time(double deviation_rad, double rate_rad_s, double accel_rad_s2) noexcept {
  // Bang-bang to the origin of the double integrator: full acceleration toward the switching
  // curve d = -v |v| / (2a), then full braking along it.
  const double d = deviation_rad, v = rate_rad_s, a = accel_rad_s2;
  const double side = d + v * std::abs(v) / (2.0 * a) > 0.0 ? 1.0 : -1.0;
  return (side * v + 2.0 * std::sqrt(std::max(side * d * a + 0.5 * v * v, 0.0))) / a;
}

double tilt_lever_rate(double deviation_rad, double rate_rad_s, double free_rate_rad_s,
                       double time_to_go_s, double accel_max_rad_s2, double max_deviation_rad,
                       double dt_s) noexcept {
  const double step = accel_max_rad_s2 * dt_s;
  const double window_lo = rate_rad_s - step, window_hi = rate_rad_s + step;
  const double wanted = std::clamp(free_rate_rad_s, window_lo, window_hi);
  if (!(time_to_go_s > 0.0) || !(dt_s > 0.0) || !(accel_max_rad_s2 > 0.0)) return wanted;
  // Planned with half the cap, the other half the reserve for a tilt that fell behind: after
  // this period at rate r the deviation must still come to rest on the target by the impact.
  const double plan = 0.5 * accel_max_rad_s2;
  const double after = std::max(time_to_go_s - dt_s, 0.0);
  const auto admissible = [&](double r) {
    const double d = deviation_rad + r * dt_s;
    return std::abs(d) <= max_deviation_rad && rest_time(d, r, plan) <= after;
  };
  if (admissible(wanted)) return wanted;
  // The way back: full braking toward the switching curve, inside the window.
  const double d = deviation_rad;
  const double v = rate_rad_s;
  const double toward = d + v * std::abs(v) / (2.0 * plan) > 0.0 ? window_lo : window_hi;
  if (!admissible(toward)) return toward;  // out of reach: the cap holds, the return is fastest
  // The admissible rate nearest the wanted one on the way between them.
  double ok = toward, bad = wanted;
  for (int i = 0; i < 30; ++i) {
    const double mid = 0.5 * (ok + bad);
    (admissible(mid) ? ok : bad) = mid;
  }
  return ok;
}

Vec2 tilt_of_normal(const Vec3& normal) noexcept {
  const Vec3 n = normal.normalized();
  return {std::asin(std::clamp(-n.y(), -1.0, 1.0)), std::atan2(n.x(), n.z())};
}

Landing landing(const Vec3& p_ball, const Vec3& v_ball, double z_hit_m,
                double gravity_mps2) noexcept {
  Landing out;
  out.point_m = p_ball.head<2>();
  const double drop = p_ball.z() - z_hit_m;
  if (drop <= 0.0 || gravity_mps2 <= 0.0) return out;
  const double vz = v_ball.z();
  out.time_s = (vz + std::sqrt(vz * vz + 2.0 * gravity_mps2 * drop)) / gravity_mps2;
  out.point_m += v_ball.head<2>() * out.time_s;
  return out;
}

Intercept intercept(const Landing& land, const Vec2& p_paddle, double radius_m,
                    double min_time_s) noexcept {
  Intercept out;
  if (land.time_s <= 0.0 || radius_m <= 0.0) return out;
  const Vec2 miss = land.point_m - p_paddle;
  out.weight = std::clamp((miss.norm() - radius_m) / radius_m, 0.0, 1.0);
  out.velocity_mps = miss / std::max(land.time_s, min_time_s);
  return out;
}

Vec2 reach_aim(const Vec2& landing_m, double reach_m, double rim_offset_m) noexcept {
  const double d = landing_m.norm();
  if (d <= reach_m || d < 1e-9) return landing_m;
  return landing_m * (std::max(std::min(d - rim_offset_m, reach_m), 0.0) / d);
}

Vec2 return_tilt(const Vec2& landing_m, const Vec2& center, double v_in, double v_out,
                 double gravity_mps2) noexcept {
  const Vec2 back = center - landing_m;
  const double dist = back.norm();
  if (dist < 1e-9 || v_out <= 1e-6 || v_in + v_out <= 1e-6) return Vec2::Zero();
  const double u = dist * gravity_mps2 / (2.0 * v_out);
  const double theta = std::atan(u / (v_in + v_out));
  const Vec2 h = back / dist;
  return tilt_of_normal(Vec3(std::sin(theta) * h.x(), std::sin(theta) * h.y(), std::cos(theta)));
}

Vec2 reach_guard(const Vec2& v_xy, const Vec2& p_paddle, double reach_m) noexcept {
  const double r = p_paddle.norm();
  if (r < 1e-9) return v_xy;
  const Vec2 radial = p_paddle / r;
  const double v_r = v_xy.dot(radial);
  const double cap = kReachGain * (reach_m - r);
  return v_r > cap ? Vec2(v_xy + (cap - v_r) * radial) : v_xy;
}

}  // namespace law

double launch_speed_for_apex(double height_m, double gravity_mps2, double drag_per_m) noexcept {
  const double h = std::max(height_m, 0.0);
  if (drag_per_m <= 1e-9) return std::sqrt(2.0 * gravity_mps2 * h);
  // Rising against v' = -g - k v^2 reaches h = ln(1 + k v0^2 / g) / (2k).
  return std::sqrt(gravity_mps2 / drag_per_m * std::expm1(2.0 * drag_per_m * h));
}

namespace {

// The ball's speed at the coming impact (v_in, down) and the one the apex target needs after it
// (v_out, up).
struct ImpactSpeeds {
  double v_in = 0.0;
  double v_out = 0.0;
};
ImpactSpeeds impact_speeds(const LawParams& p, const LawInput& in, const BallModel& ball) {
  const double z_hit = in.paddle_position_m.z() + ball.radius_m;
  const double drop = std::max(in.ball_position_m.z() - z_hit, 0.0);
  const double vz = in.ball_velocity_mps.z();
  ImpactSpeeds s;
  s.v_in = std::sqrt(vz * vz + 2.0 * ball.gravity_mps2 * drop);
  // The ball's centre to `apex_height_m` above the paddle's home, as the run summary scores it.
  const double climb = in.paddle_home_z_m + p.apex_height_m - z_hit;
  s.v_out = launch_speed_for_apex(climb, ball.gravity_mps2, ball.drag_per_m);
  return s;
}

// The mirror gain that makes eq. (1)'s z term reach the paddle speed the apex target needs at the
// coming impact: u = (v_out - e v_in) / (1 + e), reached when the ball arrives at v_in.
double regulated_mirror_gain(const LawParams& p, const LawInput& in, const BallModel& ball) {
  const auto [v_in, v_out] = impact_speeds(p, in, ball);
  const double u = (v_out - ball.restitution * v_in) / (1.0 + ball.restitution);
  const double ln = std::log(v_in + 1.0);
  if (ln < 1e-6) return 0.0;
  return std::clamp(u / ln, -p.l, p.l);
}

}  // namespace

PaddleTwist paddle_twist(const LawParams& p, const LawInput& in, const BallModel& ball) noexcept {
  PaddleTwist out;
  const Vec2 pb = in.ball_position_m.head<2>();
  const Vec2 vb = in.ball_velocity_mps.head<2>();
  const Vec2 pp = in.paddle_position_m.head<2>();
  const Vec2 offset = pb - p.center;
  const double vzb = in.ball_velocity_mps.z();
  const bool regulated = p.mode == LawMode::kRegulated;

  Vec2 v_xy = regulated ? law::eq1_xy_implicit(p.Kp, p.Kv, pb, pp, vb)
                        : law::eq1_xy(p.Kp, p.Kv, pb, pp, vb, in.paddle_velocity_mps.head<2>());
  double vz_intercept = 0.0;
  // The centre's reach at the paddle's height, kept a margin inside (reach-aware only).
  // (None at a height no face-up paddle reaches, which the kinematics never give: no guard then.)
  const double reach_m = in.reach.centre_at(in.paddle_position_m.z()) - p.reach_margin_m;
  const bool reach_aware = regulated && p.reach_aware && reach_m > 0.0;
  law::Landing land;
  if (regulated && p.intercept && vzb < 0.0) {
    // The mirror follows the ball; a ball falling far from the paddle needs it to be met instead.
    land = law::landing(in.ball_position_m, in.ball_velocity_mps,
                        in.paddle_position_m.z() + ball.radius_m, ball.gravity_mps2);
    out.rim_intercept = reach_aware && land.time_s > 0.0 && land.point_m.norm() > reach_m;
    law::Landing aim = land;
    if (out.rim_intercept) aim.point_m = law::reach_aim(land.point_m, reach_m, p.rim_offset_m);
    const law::Intercept go = law::intercept(aim, pp, p.intercept_radius_m, p.intercept_min_time_s);
    v_xy = (1.0 - go.weight) * v_xy + go.weight * go.velocity_mps;
    out.intercept_weight = go.weight;
    // Toward the base (the base frame's origin) the elbow folds at its speed limit; going down
    // at the same time lets the shoulder share the motion, and the ball falls for longer.
    const double r_m = pp.norm();
    const double v_radial = r_m > 1e-6 ? go.velocity_mps.dot(pp) / r_m : 0.0;
    vz_intercept = go.weight * p.intercept_descent * std::min(v_radial, 0.0);
  }
  if (reach_aware) v_xy = law::reach_guard(v_xy, pp, reach_m);

  out.l_effective = regulated ? regulated_mirror_gain(p, in, ball) : p.l;
  double vz = law::eq1_z(out.l_effective, vzb) * law::z_taper(offset) + vz_intercept;
  // The paper's paddle height is never regulated and drifts; hold it while the ball rises.
  if (regulated && vzb > 0.0) vz += p.Kz * (in.paddle_home_z_m - in.paddle_position_m.z());
  vz = law::z_cap(vz, p.s);
  // Never down into the surface the base stands on (regulated only; the paper's law as written).
  if (regulated) vz = std::max(vz, law::kReachGain * (p.paddle_floor_m - in.paddle_position_m.z()));

  Vec2 theta_des = law::limit_accel(law::eq3_tilt_target(p.c, offset), offset, vb, p.r, p.m);
  if (regulated) {
    // Lateral damping: tilt against the ball's xy velocity (roll pushes -y, pitch pushes +x).
    theta_des += p.K_tilt_v * Vec2(vb.y(), -vb.x());
    if (out.rim_intercept) {
      // Met off-centre beyond the centre's reach: tilted back to send the ball to the axis.
      const auto [v_in, v_out] = impact_speeds(p, in, ball);
      theta_des = law::return_tilt(land.point_m, p.center, v_in, v_out, ball.gravity_mps2);
    }
    theta_des = theta_des.cwiseMax(-p.max_tilt_rad).cwiseMin(p.max_tilt_rad);
  }
  out.theta_des = theta_des;
  Vec2 theta_ref = theta_des;
  Vec2 omega_feed = Vec2::Zero();
  if (regulated && p.tilt_lever && in.period_s > 0.0) {
    // When the ball meets the paddle rising at vz (the landing at the paddle's height, seen from
    // the paddle); none: the offset comes back as the cap allows.
    const double t_go = law::landing(in.ball_position_m, in.ball_velocity_mps - Vec3(0.0, 0.0, vz),
                                     in.paddle_position_m.z() + ball.radius_m, ball.gravity_mps2)
                            .time_s;
    // Free during the stroke (the ball falling): the tilt the lever's joint motion carries.
    const Vec2 free = vzb < 0.0 ? Vec2(p.tilt_lever_rate_per_mps * vz) : Vec2::Zero();
    for (int i = 0; i < 2; ++i) {
      out.tilt_lever.rate_rad_s[i] =
          law::tilt_lever_rate(in.tilt_lever.offset_rad[i], in.tilt_lever.rate_rad_s[i], free[i],
                               t_go, p.tilt_lever_accel_max_rad_s2, p.max_tilt_rad, in.period_s);
    }
    out.tilt_lever.offset_rad = in.tilt_lever.offset_rad + out.tilt_lever.rate_rad_s * in.period_s;
    theta_ref += out.tilt_lever.offset_rad;
    omega_feed = out.tilt_lever.rate_rad_s;
  }
  const Vec2 omega =
      law::tilt_rate(p.K_theta, theta_ref, law::tilt_of_normal(in.paddle_normal)) + omega_feed;

  out.task << v_xy, vz, omega;
  return out;
}

}  // namespace juggler::core
