// What both engines share: the plant's lifecycle, the servo's reference, hit counting, faults
// and outputs (plant.hpp); the engines are sim_backend/src/simbody/ and sim_backend/src/mujoco/.
#include "juggler/sim/plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "plant_engine.hpp"

namespace juggler::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

hal::Nanos checked_period_ns(double period_s) {
  if (!(period_s >= 1e-6 && period_s <= 1.0)) {
    throw std::invalid_argument("sim::Plant: period must be in [1 us, 1 s], got " +
                                std::to_string(period_s));
  }
  return hal::to_nanos(period_s);
}

std::int64_t monotonic_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

const char* to_string(PlantFault f) noexcept {
  switch (f) {
    case PlantFault::kNone: return "none";
    case PlantFault::kEngineError: return "engine_error";
    case PlantFault::kNonFiniteState: return "non_finite_state";
    case PlantFault::kSingularInertia: return "singular_inertia";
    case PlantFault::kContactOverflow: return "contact_overflow";
    case PlantFault::kConstraintOverflow: return "constraint_overflow";
    case PlantFault::kBadPosition: return "bad_position";
    case PlantFault::kBadVelocity: return "bad_velocity";
    case PlantFault::kBadAcceleration: return "bad_acceleration";
    case PlantFault::kBadControl: return "bad_control";
    case PlantFault::kCount: break;
  }
  return "unknown";
}

ServoLaw ServoLaw::from(const core::RobotModel& model, const PlantParams& p,
                        double period_s) noexcept {
  ServoLaw law;
  const double w = 2.0 * kPi * p.servo_bandwidth_hz;
  law.kp = w * w;
  law.kd = 2.0 * p.servo_damping_ratio * w;
  for (std::size_t j = 0; j < kArmJoints; ++j) law.tau_max[j] = model.joints[j].tau_max_Nm;
  law.ticks_per_period =
      std::max(1, static_cast<int>(std::ceil(period_s * p.servo_rate_hz - 1e-9)));
  return law;
}

void HitTracker::sample(double t_s, double penetration_m, double approach_speed_mps,
                        bool touching) noexcept {
  penetration_m_ = penetration_m;
  if (touching && !in_contact_) {
    if (!ever_contacted_ || t_s - last_contact_end_s_ >= debounce_s_) {
      ++hits_;
      impact_speed_mps_ = approach_speed_mps_;  // the sample before the touch
      rebound_speed_mps_ = 0.0;
    }
    ever_contacted_ = true;
  } else if (!touching && in_contact_) {
    last_contact_end_s_ = t_s;
    rebound_speed_mps_ = -approach_speed_mps;
  }
  in_contact_ = touching;
  approach_speed_mps_ = approach_speed_mps;
}

RelativeContact relative_contact(const Eigen::Vector3d& ball_p, const Eigen::Vector3d& ball_v,
                                 const Eigen::Isometry3d& W_T_paddle,
                                 const Eigen::Vector3d& paddle_v, const Eigen::Vector3d& paddle_w,
                                 double ball_radius_m, const core::Paddle& paddle) noexcept {
  RelativeContact out;
  const Eigen::Vector3d centre_P = W_T_paddle.inverse() * ball_p;
  out.disk =
      sphere_disk_contact(centre_P, ball_radius_m, paddle.radius_m, 0.5 * paddle.thickness_m);
  const Eigen::Vector3d n_W = W_T_paddle.linear() * out.disk.normal_P;
  const Eigen::Vector3d point_W = W_T_paddle * out.disk.point_P;
  const Eigen::Vector3d v_point = paddle_v + paddle_w.cross(point_W - W_T_paddle.translation());
  out.approach_speed_mps = -(ball_v - v_point).dot(n_W);
  return out;
}

Eigen::Matrix3d inertia_about_origin(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& R,
                                     const Eigen::Vector3d& I_c) noexcept {
  const Eigen::Matrix3d rotated = R * I_c.asDiagonal() * R.transpose();
  const Eigen::Matrix3d shift =
      m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  const Eigen::Matrix3d I = rotated + shift;
  return 0.5 * (I + I.transpose());
}

LumpedLink link_mass_properties(const core::RobotModel& model, std::size_t j) noexcept {
  const core::Joint& joint = model.joints[j];
  LumpedLink out;
  out.mass_kg = joint.link.mass_kg;
  out.com_m = joint.link.com_m;
  out.inertia_origin_kgm2 =
      inertia_about_origin(joint.link.mass_kg, joint.link.com_m, Eigen::Matrix3d::Identity(),
                           joint.link.principal_inertia_kgm2);
  if (j == kArmJoints - 1) {
    // The paddle disk, welded to link 7, lumped into it.
    const core::Paddle& paddle = model.paddle;
    const double r = paddle.radius_m;
    const double t = paddle.thickness_m;
    const double mp = paddle.mass_kg;
    const Eigen::Vector3d I_disk(mp * (3 * r * r + t * t) / 12.0, mp * (3 * r * r + t * t) / 12.0,
                                 mp * r * r / 2.0);
    const Eigen::Vector3d p = paddle.L7_T_paddle.translation();
    out.inertia_origin_kgm2 += inertia_about_origin(mp, p, paddle.L7_T_paddle.linear(), I_disk);
    out.com_m = (out.mass_kg * out.com_m + mp * p) / (out.mass_kg + mp);
    out.mass_kg += mp;
  }
  return out;
}

void check_plant_inputs(const core::RobotModel& model, const Scenario& scenario) {
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const core::Joint& joint = model.joints[j];
    if (!(joint.link.mass_kg > 0.0) || !(joint.tau_max_Nm > 0.0) || joint.axis.norm() < 1e-9) {
      throw std::invalid_argument(
          "sim::Plant: joint A" + std::to_string(j + 1) +
          " needs a positive link mass, a positive torque limit and an axis");
    }
  }
  const PlantParams& pp = scenario.plant;
  if (!(scenario.ball.radius_m > 0.0) || !(scenario.ball.mass_kg > 0.0) ||
      !(scenario.ball.restitution >= 0.0 && scenario.ball.restitution <= 1.0) ||
      !(scenario.ball.drag_coefficient >= 0.0) || !(pp.contact_stiffness_npm > 0.0) ||
      !(pp.integrator_accuracy > 0.0) || !(pp.servo_bandwidth_hz > 0.0) ||
      !(pp.servo_damping_ratio > 0.0) || !(pp.servo_rate_hz > 0.0) || !(pp.hit_debounce_s >= 0.0) ||
      !(pp.contact_steps >= 1)) {
    throw std::invalid_argument(
        "sim::Plant: needs a ball with positive radius and mass, restitution in [0, 1], drag >= 0, "
        "and positive contact stiffness, integrator accuracy, contact steps, servo bandwidth, "
        "damping and rate");
  }
  if (!std::isfinite(pp.floor_z_m) ||
      !(scenario.ball.start_position_m.z() - scenario.ball.radius_m >= pp.floor_z_m)) {
    throw std::invalid_argument(
        "sim::Plant: the ball must start above the floor (sim.plant.floor_z_m " +
        std::to_string(pp.floor_z_m) + " m)");
  }
}

Plant::Plant(const core::RobotModel& model, const Scenario& scenario, double period_s,
             const core::Vec7& q_initial_rad)
    : engine_kind_(scenario.engine), period_ns_(checked_period_ns(period_s)) {
  check_plant_inputs(model, scenario);
  period_s_ = hal::to_seconds(period_ns_);
  ball_on_floor_z_m_ = scenario.plant.floor_z_m + scenario.ball.radius_m;
  engine_ = scenario.engine == Engine::kMujoco
                ? make_mujoco_engine(model, scenario, period_s_, q_initial_rad)
                : make_simbody_engine(model, scenario, period_s_, q_initial_rad);
  q_cmd_ = q_initial_rad;
  q_seg_start_ = q_initial_rad;
  refresh_outputs();
}

Plant::~Plant() = default;

void Plant::set_command(const core::Vec7& q_cmd_rad) noexcept { q_cmd_ = q_cmd_rad; }

bool Plant::step() noexcept {
  if (fault_ != PlantFault::kNone) return false;
  const std::int64_t t0_ns = monotonic_ns();
  // The reference for this period: the line from the previous command (reached now) to this one.
  const core::Vec7 v = (q_cmd_ - q_seg_start_) / period_s_;
  const core::Vec7 a = (v - v_seg_) / period_s_;
  ServoSegment seg;
  seg.t0_s = static_cast<double>(steps_) * period_s_;
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    const int i = static_cast<int>(j);
    seg.q0[j] = q_seg_start_[i];
    seg.v[j] = v[i];
    seg.a[j] = a[i];
  }
  q_seg_start_ = q_cmd_;
  v_seg_ = v;

  const char* detail = "";
  PlantFault f = engine_->advance(seg, period_s_, detail);
  EngineOutputs o;
  if (f == PlantFault::kNone) {
    engine_->read(o);
    if (!o.q.allFinite() || !o.qdot.allFinite() || !o.ball_p.allFinite() || !o.ball_v.allFinite()) {
      f = PlantFault::kNonFiniteState;
      detail = "a joint or ball state became NaN or infinite";
    }
  }
  if (f != PlantFault::kNone) {
    fault_ = f;
    fault_time_ns_ = time_ns() + period_ns_;  // during the step that would have ended there
    fault_detail_ = detail;
    step_wall_ns_ += monotonic_ns() - t0_ns;
    return false;
  }
  ++steps_;
  if (o.ball_p.z() < ball_on_floor_z_m_) {
    // The floor: a dead one, so a dropped ball comes to rest where it fell (no bounce back into
    // the workspace) instead of falling on through the world.
    engine_->reset_ball(Eigen::Vector3d(o.ball_p.x(), o.ball_p.y(), ball_on_floor_z_m_),
                        Eigen::Vector3d::Zero());
  }
  refresh_outputs();
  step_wall_ns_ += monotonic_ns() - t0_ns;
  return true;
}

void Plant::reset_ball(const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps) {
  if (!position_m.allFinite() || !velocity_mps.allFinite()) {
    throw std::invalid_argument("sim::Plant: a ball's position and velocity must be finite");
  }
  engine_->reset_ball(position_m, velocity_mps);
  refresh_outputs();
}

void Plant::refresh_outputs() noexcept {
  EngineOutputs o;
  engine_->read(o);
  q_ = o.q;
  qdot_ = o.qdot;
  tau_ = o.tau_drive;
  truth_.ball_position_m = o.ball_p;
  truth_.ball_velocity_mps = o.ball_v;
  truth_.W_T_paddle = o.W_T_paddle;
  truth_.paddle_velocity_mps = o.paddle_v;
  truth_.paddle_angular_velocity_rad_s = o.paddle_w;
  const HitTracker& h = engine_->hits;
  truth_.penetration_m = h.penetration_m();
  truth_.hits = h.hits();
  truth_.in_contact = h.in_contact();
  truth_.impact_speed_mps = h.impact_speed_mps();
  truth_.rebound_speed_mps = h.rebound_speed_mps();
}

bool Plant::allocates_in_step() const noexcept { return engine_->allocates_in_step(); }

PlantStats Plant::stats() const noexcept {
  PlantStats st = engine_->stats();
  st.steps = steps_;
  st.step_wall_ns = step_wall_ns_;
  return st;
}

ContactParams Plant::contact_params() const noexcept { return engine_->contact_params(); }

core::PaddleKinematics Plant::engine_paddle_kinematics(const core::Vec7& q_rad) const {
  return engine_->paddle_kinematics(q_rad);
}

Eigen::Matrix<double, core::kJoints, core::kJoints> Plant::engine_mass_matrix(
    const core::Vec7& q_rad) const {
  return engine_->mass_matrix(q_rad);
}

core::Vec7 Plant::engine_holding_torque(const core::Vec7& q_rad) const {
  return engine_->holding_torque(q_rad);
}

}  // namespace juggler::sim
