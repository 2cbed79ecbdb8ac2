#include "juggler/sim/plant.hpp"

#include <Simbody.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "juggler/sim/contact.hpp"

namespace juggler::sim {
namespace {

constexpr double kGravity_mps2 = 9.81;
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kN = static_cast<std::size_t>(core::kJoints);

SimTK::Vec3 to_simtk(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d to_eigen(const SimTK::Vec3& v) { return {v[0], v[1], v[2]}; }

SimTK::Rotation to_rotation(const Eigen::Matrix3d& R) {
  SimTK::Mat33 m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = R(r, c);
  }
  return SimTK::Rotation(m, true);  // the model's rotations are orthonormal already
}

Eigen::Isometry3d to_eigen(const SimTK::Transform& X) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = X.R().asMat33()(r, c);
    T.translation()(r) = X.p()[r];
  }
  return T;
}

/// Inertia (kg m^2) about the body origin, in body axes, of a body with mass m, centre of mass c
/// and principal inertia diag(I_c) about c along axes rotated by R from the body axes.
Eigen::Matrix3d inertia_about_origin(double m, const Eigen::Vector3d& c,
                                     const Eigen::Matrix3d& R, const Eigen::Vector3d& I_c) {
  const Eigen::Matrix3d rotated = R * I_c.asDiagonal() * R.transpose();
  const Eigen::Matrix3d shift = m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  const Eigen::Matrix3d I = rotated + shift;
  return 0.5 * (I + I.transpose());
}

SimTK::MassProperties mass_properties(double m, const Eigen::Vector3d& com,
                                      const Eigen::Matrix3d& I_o) {
  const SimTK::Inertia I(I_o(0, 0), I_o(1, 1), I_o(2, 2), I_o(0, 1), I_o(0, 2), I_o(1, 2));
  return SimTK::MassProperties(m, to_simtk(com), I);
}

/// The position controller's reference across one period: a straight line from q0 at t0 with
/// velocity v, and a feed-forward acceleration a.
struct ServoSegment {
  double t0_s = 0.0;
  std::array<double, kN> q0{};
  std::array<double, kN> v{};
  std::array<double, kN> a{};
};

/// Joint armature, the reflected rotor inertia A = diag(armature_kgm2) (docs/armature.md), added
/// to the arm's mass matrix as MuJoCo does: the arm moves as (M + A) qdd = tau - bias + g. Simbody
/// has no armature on a mobilizer, and rotor bodies tied to the joints by speed couplers made a
/// step five times dearer, so the plant keeps Simbody's M and corrects the two places where the
/// arm's acceleration is not the servo's own choice:
/// - a generalized force g from outside the servo (the ball's contact) moves the arm by
///   (M + A)^-1 g, which Simbody's M produces from g - A (M + A)^-1 g;
/// - a servo torque short of what its law asked by d (the torque limit) moves it by
///   -(M + A)^-1 d: the same map applied to d.
/// Where the servo gets the torque it asks for (computed torque with A known, as KUKA's drives
/// know their rotors), M and M + A give the same acceleration, so nothing else changes. Dropped
/// against a geared rotor body: the rotor's own inertia seen by the parent link's motion, 1/N^2
/// of the armature.
class Armature {
 public:
  Armature(const SimTK::SimbodyMatterSubsystem& matter, const std::array<double, kN>& armature_kgm2)
      : matter_(matter), a_(armature_kgm2) {}

  void bind(const std::array<int, kN>& u_index, int nu) {
    u_index_ = u_index;
    m_.resize(nu, nu);
    f_.resize(nu);
  }

  [[nodiscard]] double of(std::size_t j) const { return a_[j]; }

  /// Replaces the joint-space force `g` (at `state`, realized to Position) by g - A (M + A)^-1 g.
  void map(const SimTK::State& state, std::array<double, kN>& g) const {
    matter_.calcM(state, m_);
    Eigen::Matrix<double, kN, kN> ma;
    Eigen::Matrix<double, kN, 1> gv;
    for (std::size_t r = 0; r < kN; ++r) {
      for (std::size_t c = 0; c < kN; ++c) {
        ma(static_cast<int>(r), static_cast<int>(c)) = m_(u_index_[r], u_index_[c]);
      }
      ma(static_cast<int>(r), static_cast<int>(r)) += a_[r];
      gv(static_cast<int>(r)) = g[r];
    }
    const Eigen::Matrix<double, kN, 1> x = ma.llt().solve(gv);
    for (std::size_t j = 0; j < kN; ++j) g[j] -= a_[j] * x(static_cast<int>(j));
  }

  /// The contact force `F_G` (ground frame) at `station_B` of `body` as arm joint forces, mapped
  /// (see map), added to `mobility_forces`.
  void add_contact(const SimTK::State& state, SimTK::MobilizedBodyIndex body,
                   const SimTK::Vec3& station_B, const SimTK::Vec3& F_G,
                   SimTK::Vector& mobility_forces) const {
    matter_.multiplyByStationJacobianTranspose(state, body, station_B, F_G, f_);
    std::array<double, kN> g{};
    for (std::size_t j = 0; j < kN; ++j) g[j] = f_[u_index_[j]];
    map(state, g);
    for (std::size_t j = 0; j < kN; ++j) mobility_forces[u_index_[j]] += g[j];
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  std::array<double, kN> a_;
  std::array<int, kN> u_index_{};
  mutable SimTK::Matrix m_;  // scratch, sized once
  mutable SimTK::Vector f_;
};

/// The robot's own joint position controller, a digital servo: at each servo tick it computes
/// torque (Simbody's inverse dynamics with gravity, plus the armature's A qdd) for a critically
/// damped PD error law plus the feed-forward acceleration, clamps it to each joint's limit and
/// holds it until the next tick. It does not know about the ball: contact forces are
/// disturbances to it, as on the real arm. Holding the torque (instead of evaluating the law at
/// every integrator stage) keeps the inverse dynamics out of the integrator's inner loop and
/// leaves the ODE smooth within a tick.
class ServoLaw {
 public:
  ServoLaw(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::Force::Gravity& gravity,
           const std::array<SimTK::MobilizedBody::Pin, kN>& pins,
           const std::array<double, kN>& tau_max, double kp, double kd, const Armature* armature)
      : matter_(matter), gravity_(gravity), pins_(pins), tau_max_(tau_max), kp_(kp), kd_(kd),
        armature_(armature) {}

  /// Sizes the scratch vectors once the topology is known.
  void bind(const std::array<int, kN>& u_index, int nu) {
    u_index_ = u_index;
    udot_.resize(nu);
    udot_ = 0.0;
    residual_.resize(nu);
    residual_ = 0.0;
  }

  /// Drive torques for `state` (realized to Velocity) against `seg`, clamped, in `tau_drive`;
  /// in `tau_applied` the torques Simbody's arm (which has no armature) must receive to move as
  /// the arm with armature does under `tau_drive`.
  void torques(const SimTK::State& state, const ServoSegment& seg,
               std::array<double, kN>& tau_applied, std::array<double, kN>& tau_drive) {
    const double s = state.getTime() - seg.t0_s;
    for (std::size_t j = 0; j < kN; ++j) {
      const double q = pins_[j].getOneQ(state, SimTK::MobilizerQIndex(0));
      const double u = pins_[j].getOneU(state, SimTK::MobilizerUIndex(0));
      const double e = seg.q0[j] + seg.v[j] * s - q;
      const double edot = seg.v[j] - u;
      udot_[u_index_[j]] = seg.a[j] + kp_ * e + kd_ * edot;
    }
    matter_.calcResidualForceIgnoringConstraints(state, no_mobility_forces_,
                                                 gravity_.getBodyForces(state), udot_, residual_);
    std::array<double, kN> shortfall{};
    bool clamped = false;
    for (std::size_t j = 0; j < kN; ++j) {
      // The drive's torque includes its rotor's, A qdd, as KUKA's controller knows its drives.
      const double a = armature_ != nullptr ? armature_->of(j) : 0.0;
      const double needed = residual_[u_index_[j]] + a * udot_[u_index_[j]];
      tau_drive[j] = std::clamp(needed, -tau_max_[j], tau_max_[j]);
      shortfall[j] = needed - tau_drive[j];
      clamped = clamped || shortfall[j] != 0.0;
    }
    if (clamped && armature_ != nullptr) armature_->map(state, shortfall);
    for (std::size_t j = 0; j < kN; ++j) tau_applied[j] = residual_[u_index_[j]] - shortfall[j];
  }

 private:
  const SimTK::SimbodyMatterSubsystem& matter_;
  SimTK::Force::Gravity gravity_;
  std::array<SimTK::MobilizedBody::Pin, kN> pins_;
  std::array<int, kN> u_index_{};
  std::array<double, kN> tau_max_;
  double kp_;
  double kd_;
  const Armature* armature_;  // nullptr: none
  // Scratch for the inverse dynamics, sized once so the law allocates nothing itself.
  SimTK::Vector udot_;
  SimTK::Vector residual_;
  SimTK::Vector no_mobility_forces_;
};

/// Applies the servo's held joint torques. They live outside the State: whoever changes them
/// must invalidate the State's cache at Stage::Dynamics.
class HeldJointTorques final : public SimTK::Force::Custom::Implementation {
 public:
  HeldJointTorques(const std::array<int, kN>& u_index, const std::array<double, kN>& tau)
      : u_index_(u_index), tau_(tau) {}

  void calcForce(const SimTK::State& /*state*/, SimTK::Vector_<SimTK::SpatialVec>& /*bodyForces*/,
                 SimTK::Vector_<SimTK::Vec3>& /*particleForces*/,
                 SimTK::Vector& mobilityForces) const override {
    for (std::size_t j = 0; j < kN; ++j) mobilityForces[u_index_[j]] += tau_[j];
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& /*state*/) const override { return 0.0; }

 private:
  const std::array<int, kN>& u_index_;  // filled after the topology is realized
  const std::array<double, kN>& tau_;
};

/// Geometry and material of the ball-paddle pair.
struct ContactGeometry {
  SimTK::MobilizedBody ball;
  SimTK::MobilizedBody link7;
  SimTK::Transform X_L7P;  // paddle frame in link 7
  double ball_radius_m = 0.0;
  double disk_radius_m = 0.0;
  double half_thickness_m = 0.0;

  /// Contact of the ball with the paddle at `state` (realized to Position), in the paddle frame.
  [[nodiscard]] DiskContact evaluate(const SimTK::State& state, SimTK::Transform& X_GP) const {
    X_GP = link7.getBodyTransform(state) * X_L7P;
    const SimTK::Vec3 centre_P = ~X_GP * ball.getBodyOriginLocation(state);
    return sphere_disk_contact(to_eigen(centre_P), ball_radius_m, disk_radius_m, half_thickness_m);
  }

  /// Rate at which the ball approaches the paddle along the contact normal (m/s; > 0 closing),
  /// at `state` (realized to Velocity), for the contact `c` found at the paddle pose X_GP.
  [[nodiscard]] double approach_speed(const SimTK::State& state, const DiskContact& c,
                                      const SimTK::Transform& X_GP) const {
    const SimTK::Vec3 n_G = X_GP.R() * to_simtk(c.normal_P);
    const SimTK::Vec3 point_L7 = X_L7P * to_simtk(c.point_P);
    const SimTK::Vec3 v_point = link7.findStationVelocityInGround(state, point_L7);
    return -SimTK::dot(ball.getBodyOriginVelocity(state) - v_point, n_G);
  }
};

/// Forces on the ball: quadratic air drag and the frictionless compliant contact with the paddle
/// (with its reaction on link 7, through the armature when the arm has one).
class BallForces final : public SimTK::Force::Custom::Implementation {
 public:
  BallForces(const ContactGeometry& geometry, double drag_nspm, double stiffness_npm,
             double damping_nspm, const Armature* armature)
      : geo_(geometry), drag_nspm_(drag_nspm), k_(stiffness_npm), c_(damping_nspm),
        armature_(armature) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& bodyForces,
                 SimTK::Vector_<SimTK::Vec3>& /*particleForces*/,
                 SimTK::Vector& mobilityForces) const override {
    const SimTK::MobilizedBodyIndex ball = geo_.ball.getMobilizedBodyIndex();
    const SimTK::Vec3& v_ball = geo_.ball.getBodyOriginVelocity(state);
    if (drag_nspm_ > 0.0) bodyForces[ball][1] += -drag_nspm_ * v_ball.norm() * v_ball;

    SimTK::Transform X_GP;
    const DiskContact c = geo_.evaluate(state, X_GP);
    if (c.penetration_m <= 0.0) return;
    const double f = k_ * c.penetration_m + c_ * geo_.approach_speed(state, c, X_GP);
    if (f <= 0.0) return;  // a compliant contact pushes, never pulls
    const SimTK::Vec3 F = f * (X_GP.R() * to_simtk(c.normal_P));
    bodyForces[ball][1] += F;  // through the centre: a frictionless sphere gets no torque
    const SimTK::Vec3 point_L7 = geo_.X_L7P * to_simtk(c.point_P);
    if (armature_ != nullptr) {
      armature_->add_contact(state, geo_.link7.getMobilizedBodyIndex(), point_L7, -F,
                             mobilityForces);
    } else {
      geo_.link7.applyForceToBodyPoint(state, point_L7, -F, bodyForces);
    }
  }

  SimTK::Real calcPotentialEnergy(const SimTK::State& /*state*/) const override { return 0.0; }

 private:
  ContactGeometry geo_;
  double drag_nspm_;
  double k_;
  double c_;
  const Armature* armature_;  // nullptr: none
};

hal::Nanos checked_period_ns(double period_s) {
  if (!(period_s >= 1e-6 && period_s <= 1.0)) {
    throw std::invalid_argument("sim::Plant: period must be in [1 us, 1 s], got " +
                                std::to_string(period_s));
  }
  return hal::to_nanos(period_s);
}

void check_model(const core::RobotModel& model) {
  for (std::size_t j = 0; j < kN; ++j) {
    const core::Joint& joint = model.joints[j];
    if (!(joint.link.mass_kg > 0.0) || !(joint.tau_max_nm > 0.0) || joint.axis.norm() < 1e-9) {
      throw std::invalid_argument("sim::Plant: joint A" + std::to_string(j + 1) +
                                  " needs a positive link mass, a positive torque limit and an axis");
    }
  }
}

}  // namespace

struct Plant::Impl {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity{forces, matter, SimTK::UnitVec3(0, 0, -1), kGravity_mps2};
  std::array<SimTK::MobilizedBody::Pin, kN> pins;
  std::unique_ptr<Armature> armature;  // null: the arm has none (or the scenario leaves it out)
  std::array<int, kN> u_index{};
  SimTK::MobilizedBody::Translation ball;
  ContactGeometry contact;
  ServoSegment segment;
  std::unique_ptr<ServoLaw> servo;
  std::array<double, kN> tau_held{};   // applied by HeldJointTorques
  std::array<double, kN> tau_drive{};  // the drives' torques (the servo's, clamped)
  int servo_ticks = 1;                // servo updates per plant period
  std::unique_ptr<SimTK::Integrator> integ;
  double period_s = 0.0;
  double damping_ratio = 0.0;
  double debounce_s = 0.0;

  // Servo reference bookkeeping (see set_command).
  core::Vec7 q_seg_start = core::Vec7::Zero();
  core::Vec7 v_seg = core::Vec7::Zero();

  // Hit counting, updated after every accepted integrator step.
  bool in_contact = false;
  bool ever_contacted = false;
  double last_contact_end_s = 0.0;
  std::uint64_t hits = 0;
  double penetration_m = 0.0;

  double approach_speed_mps = 0.0;  // at the last sample
  double impact_speed_mps = 0.0;
  double rebound_speed_mps = 0.0;

  void track_contact(const SimTK::State& s) {
    system.realize(s, SimTK::Stage::Velocity);
    SimTK::Transform X_GP;
    const DiskContact c = contact.evaluate(s, X_GP);
    penetration_m = c.penetration_m;
    const double approach = contact.approach_speed(s, c, X_GP);
    const bool now = penetration_m > 0.0;
    const double t = s.getTime();
    if (now && !in_contact) {
      if (!ever_contacted || t - last_contact_end_s >= debounce_s) {
        ++hits;
        impact_speed_mps = approach_speed_mps;  // the sample before the touch
        rebound_speed_mps = 0.0;
      }
      ever_contacted = true;
    } else if (!now && in_contact) {
      last_contact_end_s = t;
      rebound_speed_mps = -approach;
    }
    in_contact = now;
    approach_speed_mps = approach;
  }
};

Plant::Plant(const core::RobotModel& model, const Scenario& scenario, double period_s,
             const core::Vec7& q_initial_rad)
    : impl_(std::make_unique<Impl>()), period_ns_(checked_period_ns(period_s)) {
  check_model(model);
  const PlantParams& pp = scenario.plant;
  if (!(scenario.ball.radius_m > 0.0) || !(scenario.ball.mass_kg > 0.0) ||
      !(scenario.ball.restitution >= 0.0 && scenario.ball.restitution <= 1.0) ||
      !(scenario.ball.drag_coefficient >= 0.0) || !(pp.contact_stiffness_npm > 0.0) ||
      !(pp.integrator_accuracy > 0.0) || !(pp.servo_bandwidth_hz > 0.0) ||
      !(pp.servo_damping_ratio > 0.0) || !(pp.servo_rate_hz > 0.0) || !(pp.hit_debounce_s >= 0.0)) {
    throw std::invalid_argument(
        "sim::Plant: needs a ball with positive radius and mass, restitution in [0, 1], drag >= 0, "
        "and positive contact stiffness, integrator accuracy, servo bandwidth, damping and rate");
  }
  Impl& m = *impl_;
  m.period_s = static_cast<double>(period_ns_) * 1e-9;
  m.debounce_s = scenario.plant.hit_debounce_s;

  // The arm: each joint a pin about its axis. Simbody pins turn about the z axis shared by the
  // joint's F (parent) and M (child) frames, so both are rotated by R_align (z -> axis); the child
  // link frame then turns about `axis` by q, as in the model.
  SimTK::MobilizedBody parent = m.matter.Ground();
  const core::Paddle& paddle = model.paddle;
  for (std::size_t j = 0; j < kN; ++j) {
    const core::Joint& joint = model.joints[j];
    Eigen::Vector3d com = joint.link.com_m;
    double mass = joint.link.mass_kg;
    Eigen::Matrix3d I_o = inertia_about_origin(mass, com, Eigen::Matrix3d::Identity(),
                                               joint.link.principal_inertia_kgm2);
    if (j == kN - 1) {
      // The paddle disk, welded to link 7, lumped into it.
      const double r = paddle.radius_m;
      const double t = paddle.thickness_m;
      const double mp = paddle.mass_kg;
      const Eigen::Vector3d I_disk(mp * (3 * r * r + t * t) / 12.0, mp * (3 * r * r + t * t) / 12.0,
                                   mp * r * r / 2.0);
      const Eigen::Vector3d p = paddle.L7_T_paddle.translation();
      I_o += inertia_about_origin(mp, p, paddle.L7_T_paddle.linear(), I_disk);
      com = (mass * com + mp * p) / (mass + mp);
      mass += mp;
    }
    const Eigen::Vector3d& rpy = joint.origin_rpy_rad;
    const SimTK::Rotation R_PJ(SimTK::SpaceRotationSequence, rpy.x(), SimTK::XAxis, rpy.y(),
                               SimTK::YAxis, rpy.z(), SimTK::ZAxis);
    const Eigen::Vector3d axis = joint.axis.normalized();
    const SimTK::Rotation R_align = to_rotation(
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix());
    const SimTK::Transform X_PF(R_PJ * R_align, to_simtk(joint.origin_xyz_m));
    const SimTK::Transform X_BM(R_align, SimTK::Vec3(0));
    m.pins[j] = SimTK::MobilizedBody::Pin(parent, X_PF, SimTK::Body::Rigid(mass_properties(mass, com, I_o)), X_BM);
    parent = m.pins[j];
  }

  // The ball. Contact is frictionless and drag acts through the centre, so nothing ever spins
  // it: a translation-only mobilizer is exact and spares the integrator four quaternion states.
  const BallParams& b = scenario.ball;
  const SimTK::Body::Rigid ball_body(
      SimTK::MassProperties(b.mass_kg, SimTK::Vec3(0), SimTK::UnitInertia::sphere(b.radius_m)));
  m.ball = SimTK::MobilizedBody::Translation(m.matter.Ground(), SimTK::Transform(), ball_body,
                                             SimTK::Transform());

  m.contact.ball = m.ball;
  m.contact.link7 = m.pins[kN - 1];
  m.contact.X_L7P = SimTK::Transform(to_rotation(paddle.L7_T_paddle.linear()),
                                     to_simtk(Eigen::Vector3d(paddle.L7_T_paddle.translation())));
  m.contact.ball_radius_m = b.radius_m;
  m.contact.disk_radius_m = paddle.radius_m;
  m.contact.half_thickness_m = 0.5 * paddle.thickness_m;

  const double k = scenario.plant.contact_stiffness_npm;
  m.damping_ratio = damping_ratio_for_restitution(b.restitution);
  const double c = 2.0 * m.damping_ratio * std::sqrt(k * b.mass_kg);  // the paddle side is ~inf mass
  const double drag_nspm = drag_per_m(b) * b.mass_kg;  // F = -drag_nspm |v| v
  std::array<double, kN> armature_kgm2{};
  bool any_armature = false;
  for (std::size_t j = 0; j < kN; ++j) {
    armature_kgm2[j] = scenario.plant.armature ? model.joints[j].armature_kgm2 : 0.0;
    any_armature = any_armature || armature_kgm2[j] > 0.0;
  }
  if (any_armature) m.armature = std::make_unique<Armature>(m.matter, armature_kgm2);
  SimTK::Force::Custom(m.forces, new BallForces(m.contact, drag_nspm, k, c, m.armature.get()));

  const double w = 2.0 * kPi * scenario.plant.servo_bandwidth_hz;
  std::array<double, kN> tau_max{};
  for (std::size_t j = 0; j < kN; ++j) tau_max[j] = model.joints[j].tau_max_nm;
  m.servo = std::make_unique<ServoLaw>(m.matter, m.gravity, m.pins, tau_max, w * w,
                                       2.0 * scenario.plant.servo_damping_ratio * w,
                                       m.armature.get());
  SimTK::Force::Custom(m.forces, new HeldJointTorques(m.u_index, m.tau_held));
  m.servo_ticks = std::max(1, static_cast<int>(std::ceil(m.period_s * scenario.plant.servo_rate_hz - 1e-9)));

  m.system.realizeTopology();
  SimTK::State state = m.system.getDefaultState();
  for (std::size_t j = 0; j < kN; ++j) m.u_index[j] = m.pins[j].getFirstUIndex(state);
  m.servo->bind(m.u_index, state.getNU());
  if (m.armature) m.armature->bind(m.u_index, state.getNU());

  for (std::size_t j = 0; j < kN; ++j) {
    m.pins[j].setOneQ(state, SimTK::MobilizerQIndex(0), q_initial_rad[static_cast<int>(j)]);
    m.pins[j].setOneU(state, SimTK::MobilizerUIndex(0), 0.0);
    m.segment.q0[j] = q_initial_rad[static_cast<int>(j)];
  }
  m.ball.setQ(state, to_simtk(b.start_position_m));
  m.ball.setU(state, to_simtk(b.start_velocity_mps));
  m.q_seg_start = q_initial_rad;
  q_cmd_ = q_initial_rad;

  if (scenario.plant.integrator == PlantParams::Integrator::kRungeKutta2) {
    m.integ = std::make_unique<SimTK::RungeKutta2Integrator>(m.system);
  } else {
    m.integ = std::make_unique<SimTK::RungeKutta3Integrator>(m.system);
  }
  m.integ->setAccuracy(scenario.plant.integrator_accuracy);
  // Stop exactly at every servo tick (the held torque changes there) and hand back every
  // internal step so no contact between two ticks goes uncounted.
  m.integ->setAllowInterpolation(false);
  m.integ->setReturnEveryInternalStep(true);
  m.integ->setInitialStepSize(m.period_s);
  // The torque that holds the initial pose, so the state at t = 0 reports it.
  m.system.realize(state, SimTK::Stage::Velocity);
  m.servo->torques(state, m.segment, m.tau_held, m.tau_drive);
  m.integ->initialize(state);
  m.track_contact(m.integ->getState());
  refresh_outputs();
}

Plant::~Plant() = default;

void Plant::set_command(const core::Vec7& q_cmd_rad) noexcept { q_cmd_ = q_cmd_rad; }

void Plant::step() {
  Impl& m = *impl_;
  // The reference for this period: the line from the previous command (reached now) to this one.
  const core::Vec7 v = (q_cmd_ - m.q_seg_start) / m.period_s;
  const core::Vec7 a = (v - m.v_seg) / m.period_s;
  m.segment.t0_s = static_cast<double>(steps_) * m.period_s;
  for (std::size_t j = 0; j < kN; ++j) {
    const int i = static_cast<int>(j);
    m.segment.q0[j] = m.q_seg_start[i];
    m.segment.v[j] = v[i];
    m.segment.a[j] = a[i];
  }
  m.q_seg_start = q_cmd_;
  m.v_seg = v;

  const double t_end = static_cast<double>(steps_ + 1) * m.period_s;
  try {
    for (int tick = 0; tick < m.servo_ticks; ++tick) {
      const double t_tick_end =
          tick + 1 == m.servo_ticks
              ? t_end
              : m.segment.t0_s + m.period_s * static_cast<double>(tick + 1) / m.servo_ticks;
      const SimTK::State& s = m.integ->getState();
      m.system.realize(s, SimTK::Stage::Velocity);
      m.servo->torques(s, m.segment, m.tau_held, m.tau_drive);
      // The held torque lives outside the State: the cached forces and derivatives are stale.
      m.integ->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
      while (m.integ->getTime() < t_tick_end) {
        (void)m.integ->stepTo(t_tick_end);
        m.track_contact(m.integ->getState());
      }
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("sim::Plant: Simbody step failed: ") + e.what());
  }
  ++steps_;
  refresh_outputs();
}

void Plant::reset_ball(const Eigen::Vector3d& position_m, const Eigen::Vector3d& velocity_mps) {
  Impl& m = *impl_;
  SimTK::State s = m.integ->getState();
  m.ball.setQ(s, to_simtk(position_m));
  m.ball.setU(s, to_simtk(velocity_mps));
  m.integ->initialize(s);
  m.in_contact = false;
  m.track_contact(m.integ->getState());
  refresh_outputs();
}

void Plant::refresh_outputs() {
  Impl& m = *impl_;
  const SimTK::State& s = m.integ->getState();
  m.system.realize(s, SimTK::Stage::Velocity);
  for (std::size_t j = 0; j < kN; ++j) {
    const int i = static_cast<int>(j);
    q_[i] = m.pins[j].getOneQ(s, SimTK::MobilizerQIndex(0));
    qdot_[i] = m.pins[j].getOneU(s, SimTK::MobilizerUIndex(0));
  }
  for (std::size_t j = 0; j < kN; ++j) tau_[static_cast<int>(j)] = m.tau_drive[j];

  truth_.ball_position_m = to_eigen(m.ball.getBodyOriginLocation(s));
  truth_.ball_velocity_mps = to_eigen(m.ball.getBodyOriginVelocity(s));
  const SimTK::MobilizedBody& l7 = m.pins[kN - 1];
  truth_.W_T_paddle = to_eigen(l7.getBodyTransform(s) * m.contact.X_L7P);
  truth_.paddle_velocity_mps = to_eigen(l7.findStationVelocityInGround(s, m.contact.X_L7P.p()));
  truth_.paddle_angular_velocity_radps = to_eigen(l7.getBodyAngularVelocity(s));
  truth_.penetration_m = m.penetration_m;
  truth_.hits = m.hits;
  truth_.impact_speed_mps = m.impact_speed_mps;
  truth_.rebound_speed_mps = m.rebound_speed_mps;
  truth_.in_contact = m.in_contact;
}

PlantStats Plant::stats() const noexcept {
  PlantStats st;
  st.steps = steps_;
  st.internal_steps = static_cast<std::uint64_t>(impl_->integ->getNumStepsTaken());
  st.attempted_steps = static_cast<std::uint64_t>(impl_->integ->getNumStepsAttempted());
  st.realizations = static_cast<std::uint64_t>(impl_->integ->getNumRealizations());
  return st;
}

double Plant::contact_damping_ratio() const noexcept { return impl_->damping_ratio; }

core::PaddleKinematics Plant::simbody_paddle_kinematics(const core::Vec7& q_rad) const {
  const Impl& m = *impl_;
  SimTK::State s = m.integ->getState();
  for (std::size_t j = 0; j < kN; ++j) {
    m.pins[j].setOneQ(s, SimTK::MobilizerQIndex(0), q_rad[static_cast<int>(j)]);
  }
  m.system.realize(s, SimTK::Stage::Position);
  const SimTK::MobilizedBody& l7 = m.pins[kN - 1];
  core::PaddleKinematics out;
  out.W_T_paddle = to_eigen(l7.getBodyTransform(s) * m.contact.X_L7P);
  SimTK::Matrix JF;
  m.matter.calcFrameJacobian(s, l7.getMobilizedBodyIndex(), m.contact.X_L7P.p(), JF);
  // Simbody orders a spatial vector (angular; linear); the core wants (linear; angular).
  for (std::size_t j = 0; j < kN; ++j) {
    const int col = m.u_index[j];
    for (int r = 0; r < 3; ++r) {
      out.J(r, static_cast<int>(j)) = JF(3 + r, col);
      out.J(3 + r, static_cast<int>(j)) = JF(r, col);
    }
  }
  return out;
}

}  // namespace juggler::sim
