// The Simbody engine of the plant (plant.hpp): the reference. Built as C++17 (Simbody 3.7's
// headers do not compile as C++20); nothing outside this file sees a Simbody header.
#include <Simbody.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>

#include "../plant_engine.hpp"
#include "juggler/sim/contact.hpp"

namespace juggler::sim {
namespace {

constexpr std::size_t kN = kArmJoints;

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

SimTK::MassProperties mass_properties(double m, const Eigen::Vector3d& com,
                                      const Eigen::Matrix3d& I_o) {
  const SimTK::Inertia I(I_o(0, 0), I_o(1, 1), I_o(2, 2), I_o(0, 1), I_o(0, 2), I_o(1, 2));
  return SimTK::MassProperties(m, to_simtk(com), I);
}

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

/// The shared servo law (plant_engine.hpp) on Simbody's inverse dynamics: torque for the law's
/// acceleration by Simbody's residual force with gravity, plus the armature's A qdd. Holding the
/// torque (instead of evaluating the law at every integrator stage) keeps the inverse dynamics
/// out of the integrator's inner loop and leaves the ODE smooth within a tick.
class SimbodyServo {
 public:
  SimbodyServo(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::Force::Gravity& gravity,
               const std::array<SimTK::MobilizedBody::Pin, kN>& pins, const ServoLaw& law,
               const Armature* armature)
      : matter_(matter), gravity_(gravity), pins_(pins), law_(law), armature_(armature) {}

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
    for (std::size_t j = 0; j < kN; ++j) {
      const double q = pins_[j].getOneQ(state, SimTK::MobilizerQIndex(0));
      const double u = pins_[j].getOneU(state, SimTK::MobilizerUIndex(0));
      udot_[u_index_[j]] = law_.acceleration(seg, j, state.getTime(), q, u);
    }
    matter_.calcResidualForceIgnoringConstraints(state, no_mobility_forces_,
                                                 gravity_.getBodyForces(state), udot_, residual_);
    std::array<double, kN> shortfall{};
    bool clamped = false;
    for (std::size_t j = 0; j < kN; ++j) {
      // The drive's torque includes its rotor's, A qdd, as KUKA's controller knows its drives.
      const double a = armature_ != nullptr ? armature_->of(j) : 0.0;
      const double needed = residual_[u_index_[j]] + a * udot_[u_index_[j]];
      tau_drive[j] = std::clamp(needed, -law_.tau_max[j], law_.tau_max[j]);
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
  ServoLaw law_;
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
      : geo_(geometry),
        drag_nspm_(drag_nspm),
        k_(stiffness_npm),
        c_(damping_nspm),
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

/// The Simbody engine: one MobilizedBody::Pin per joint, the ball a translation-only body, the
/// contact and drag a custom force, the servo's held torques another.
class SimbodyEngine final : public PlantEngine {
 public:
  SimbodyEngine(const core::RobotModel& model, const Scenario& scenario, double period_s,
                const core::Vec7& q_initial_rad);

  PlantFault advance(const ServoSegment& seg, double period_s,
                     const char*& detail) noexcept override;
  void reset_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& v) override;
  void read(EngineOutputs& out) const noexcept override;
  [[nodiscard]] PlantStats stats() const noexcept override;
  [[nodiscard]] ContactParams contact_params() const noexcept override { return contact_params_; }
  [[nodiscard]] bool allocates_in_step() const noexcept override { return true; }
  [[nodiscard]] core::PaddleKinematics paddle_kinematics(const core::Vec7& q) const override;
  [[nodiscard]] Eigen::Matrix<double, core::kJoints, core::kJoints> mass_matrix(
      const core::Vec7& q) const override;
  [[nodiscard]] core::Vec7 holding_torque(const core::Vec7& q) const override;

 private:
  /// A copy of the current state with the arm at rest at q, realized to Velocity.
  [[nodiscard]] SimTK::State scratch_state(const core::Vec7& q) const;
  void track_contact(const SimTK::State& s);

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity{forces, matter, SimTK::UnitVec3(0, 0, -1), kGravity_mps2};
  std::array<SimTK::MobilizedBody::Pin, kN> pins;
  std::unique_ptr<Armature> armature;  // null: the arm has none (or the scenario leaves it out)
  std::array<int, kN> u_index{};
  SimTK::MobilizedBody::Translation ball;
  ContactGeometry contact;
  ServoLaw law;
  std::unique_ptr<SimbodyServo> servo;
  std::array<double, kN> tau_held{};   // applied by HeldJointTorques
  std::array<double, kN> tau_drive{};  // the drives' torques (the servo's, clamped)
  std::unique_ptr<SimTK::Integrator> integ;
  ContactParams contact_params_;
  std::array<double, kN> armature_kgm2_{};
};

}  // namespace

SimbodyEngine::SimbodyEngine(const core::RobotModel& model, const Scenario& scenario,
                             double period_s, const core::Vec7& q_initial_rad)
    : PlantEngine(scenario.plant.hit_debounce_s),
      law(ServoLaw::from(model, scenario.plant, period_s)) {
  // The arm: each joint a pin about its axis. Simbody pins turn about the z axis shared by the
  // joint's F (parent) and M (child) frames, so both are rotated by R_align (z -> axis); the child
  // link frame then turns about `axis` by q, as in the model.
  SimTK::MobilizedBody parent = matter.Ground();
  const core::Paddle& paddle = model.paddle;
  for (std::size_t j = 0; j < kN; ++j) {
    const core::Joint& joint = model.joints[j];
    const LumpedLink link = link_mass_properties(model, j);
    const Eigen::Vector3d& rpy = joint.origin_rpy_rad;
    const SimTK::Rotation R_PJ(SimTK::SpaceRotationSequence, rpy.x(), SimTK::XAxis, rpy.y(),
                               SimTK::YAxis, rpy.z(), SimTK::ZAxis);
    const Eigen::Vector3d axis = joint.axis.normalized();
    const SimTK::Rotation R_align = to_rotation(
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix());
    const SimTK::Transform X_PF(R_PJ * R_align, to_simtk(joint.origin_xyz_m));
    const SimTK::Transform X_BM(R_align, SimTK::Vec3(0));
    pins[j] = SimTK::MobilizedBody::Pin(
        parent, X_PF,
        SimTK::Body::Rigid(mass_properties(link.mass_kg, link.com_m, link.inertia_origin_kgm2)),
        X_BM);
    parent = pins[j];
  }

  // The ball. Contact is frictionless and drag acts through the centre, so nothing ever spins
  // it: a translation-only mobilizer is exact and spares the integrator four quaternion states.
  const BallParams& b = scenario.ball;
  const SimTK::Body::Rigid ball_body(
      SimTK::MassProperties(b.mass_kg, SimTK::Vec3(0), SimTK::UnitInertia::sphere(b.radius_m)));
  ball = SimTK::MobilizedBody::Translation(matter.Ground(), SimTK::Transform(), ball_body,
                                           SimTK::Transform());

  contact.ball = ball;
  contact.link7 = pins[kN - 1];
  contact.X_L7P = SimTK::Transform(to_rotation(paddle.L7_T_paddle.linear()),
                                   to_simtk(Eigen::Vector3d(paddle.L7_T_paddle.translation())));
  contact.ball_radius_m = b.radius_m;
  contact.disk_radius_m = paddle.radius_m;
  contact.half_thickness_m = 0.5 * paddle.thickness_m;

  const double k = scenario.plant.contact_stiffness_npm;
  contact_params_.stiffness_npm = k;
  contact_params_.damping_ratio = damping_ratio_for_restitution(b.restitution);
  const double c = 2.0 * contact_params_.damping_ratio *
                   std::sqrt(k * b.mass_kg);           // the paddle side is ~inf mass
  const double drag_nspm = drag_per_m(b) * b.mass_kg;  // F = -drag_nspm |v| v
  std::array<double, kN> armature_kgm2{};
  bool any_armature = false;
  for (std::size_t j = 0; j < kN; ++j) {
    armature_kgm2[j] = scenario.plant.armature ? model.joints[j].armature_kgm2 : 0.0;
    any_armature = any_armature || armature_kgm2[j] > 0.0;
  }
  armature_kgm2_ = armature_kgm2;
  if (any_armature) armature = std::make_unique<Armature>(matter, armature_kgm2);
  SimTK::Force::Custom(forces, new BallForces(contact, drag_nspm, k, c, armature.get()));

  servo = std::make_unique<SimbodyServo>(matter, gravity, pins, law, armature.get());
  SimTK::Force::Custom(forces, new HeldJointTorques(u_index, tau_held));

  system.realizeTopology();
  SimTK::State state = system.getDefaultState();
  for (std::size_t j = 0; j < kN; ++j) u_index[j] = pins[j].getFirstUIndex(state);
  servo->bind(u_index, state.getNU());
  if (armature) armature->bind(u_index, state.getNU());

  ServoSegment hold;
  for (std::size_t j = 0; j < kN; ++j) {
    pins[j].setOneQ(state, SimTK::MobilizerQIndex(0), q_initial_rad[static_cast<int>(j)]);
    pins[j].setOneU(state, SimTK::MobilizerUIndex(0), 0.0);
    hold.q0[j] = q_initial_rad[static_cast<int>(j)];
  }
  ball.setQ(state, to_simtk(b.start_position_m));
  ball.setU(state, to_simtk(b.start_velocity_mps));

  if (scenario.plant.integrator == PlantParams::Integrator::kRungeKutta2) {
    integ = std::make_unique<SimTK::RungeKutta2Integrator>(system);
  } else {
    integ = std::make_unique<SimTK::RungeKutta3Integrator>(system);
  }
  integ->setAccuracy(scenario.plant.integrator_accuracy);
  // Stop exactly at every servo tick (the held torque changes there) and hand back every
  // internal step so no contact between two ticks goes uncounted.
  integ->setAllowInterpolation(false);
  integ->setReturnEveryInternalStep(true);
  integ->setInitialStepSize(period_s);
  // The torque that holds the initial pose, so the state at t = 0 reports it.
  system.realize(state, SimTK::Stage::Velocity);
  servo->torques(state, hold, tau_held, tau_drive);
  integ->initialize(state);
  track_contact(integ->getState());
}

void SimbodyEngine::track_contact(const SimTK::State& s) {
  system.realize(s, SimTK::Stage::Velocity);
  SimTK::Transform X_GP;
  const DiskContact c = contact.evaluate(s, X_GP);
  hits.sample(s.getTime(), c.penetration_m, contact.approach_speed(s, c, X_GP),
              c.penetration_m > 0.0);
}

PlantFault SimbodyEngine::advance(const ServoSegment& seg, double period_s,
                                  const char*& detail) noexcept {
  const double t_end = seg.t0_s + period_s;
  try {
    for (int tick = 0; tick < law.ticks_per_period; ++tick) {
      const double t_tick_end =
          tick + 1 == law.ticks_per_period
              ? t_end
              : seg.t0_s + period_s * static_cast<double>(tick + 1) / law.ticks_per_period;
      const SimTK::State& s = integ->getState();
      system.realize(s, SimTK::Stage::Velocity);
      servo->torques(s, seg, tau_held, tau_drive);
      // The held torque lives outside the State: the cached forces and derivatives are stale.
      integ->updAdvancedState().invalidateAllCacheAtOrAbove(SimTK::Stage::Dynamics);
      while (integ->getTime() < t_tick_end) {
        (void)integ->stepTo(t_tick_end);
        track_contact(integ->getState());
      }
    }
  } catch (const std::exception&) {
    detail = "Simbody's integrator threw";
    return PlantFault::kEngineError;
  }
  return PlantFault::kNone;
}

void SimbodyEngine::reset_ball(const Eigen::Vector3d& position_m,
                               const Eigen::Vector3d& velocity_mps) {
  SimTK::State s = integ->getState();
  ball.setQ(s, to_simtk(position_m));
  ball.setU(s, to_simtk(velocity_mps));
  integ->initialize(s);
  hits.restart();
  track_contact(integ->getState());
}

void SimbodyEngine::read(EngineOutputs& out) const noexcept {
  const SimTK::State& s = integ->getState();
  system.realize(s, SimTK::Stage::Velocity);
  for (std::size_t j = 0; j < kN; ++j) {
    const int i = static_cast<int>(j);
    out.q[i] = pins[j].getOneQ(s, SimTK::MobilizerQIndex(0));
    out.qdot[i] = pins[j].getOneU(s, SimTK::MobilizerUIndex(0));
    out.tau_drive[i] = tau_drive[j];
  }
  out.ball_p = to_eigen(ball.getBodyOriginLocation(s));
  out.ball_v = to_eigen(ball.getBodyOriginVelocity(s));
  const SimTK::MobilizedBody& l7 = pins[kN - 1];
  out.W_T_paddle = to_eigen(l7.getBodyTransform(s) * contact.X_L7P);
  out.paddle_v = to_eigen(l7.findStationVelocityInGround(s, contact.X_L7P.p()));
  out.paddle_w = to_eigen(l7.getBodyAngularVelocity(s));
}

PlantStats SimbodyEngine::stats() const noexcept {
  PlantStats st;
  st.internal_steps = static_cast<std::uint64_t>(integ->getNumStepsTaken());
  st.attempted_steps = static_cast<std::uint64_t>(integ->getNumStepsAttempted());
  st.realizations = static_cast<std::uint64_t>(integ->getNumRealizations());
  return st;
}

core::PaddleKinematics SimbodyEngine::paddle_kinematics(const core::Vec7& q_rad) const {
  SimTK::State s = integ->getState();
  for (std::size_t j = 0; j < kN; ++j) {
    pins[j].setOneQ(s, SimTK::MobilizerQIndex(0), q_rad[static_cast<int>(j)]);
  }
  system.realize(s, SimTK::Stage::Position);
  const SimTK::MobilizedBody& l7 = pins[kN - 1];
  core::PaddleKinematics out;
  out.W_T_paddle = to_eigen(l7.getBodyTransform(s) * contact.X_L7P);
  SimTK::Matrix JF;
  matter.calcFrameJacobian(s, l7.getMobilizedBodyIndex(), contact.X_L7P.p(), JF);
  // Simbody orders a spatial vector (angular; linear); the core wants (linear; angular).
  for (std::size_t j = 0; j < kN; ++j) {
    const int col = u_index[j];
    for (int r = 0; r < 3; ++r) {
      out.J(r, static_cast<int>(j)) = JF(3 + r, col);
      out.J(3 + r, static_cast<int>(j)) = JF(r, col);
    }
  }
  return out;
}

SimTK::State SimbodyEngine::scratch_state(const core::Vec7& q) const {
  SimTK::State s = integ->getState();
  for (std::size_t j = 0; j < kN; ++j) {
    pins[j].setOneQ(s, SimTK::MobilizerQIndex(0), q[static_cast<int>(j)]);
    pins[j].setOneU(s, SimTK::MobilizerUIndex(0), 0.0);
  }
  system.realize(s, SimTK::Stage::Velocity);
  return s;
}

Eigen::Matrix<double, core::kJoints, core::kJoints> SimbodyEngine::mass_matrix(
    const core::Vec7& q) const {
  const SimTK::State s = scratch_state(q);
  SimTK::Matrix M;
  matter.calcM(s, M);
  Eigen::Matrix<double, core::kJoints, core::kJoints> out;
  for (std::size_t r = 0; r < kN; ++r) {
    for (std::size_t c = 0; c < kN; ++c) {
      out(static_cast<int>(r), static_cast<int>(c)) = M(u_index[r], u_index[c]);
    }
    out(static_cast<int>(r), static_cast<int>(r)) += armature_kgm2_[r];
  }
  return out;
}

core::Vec7 SimbodyEngine::holding_torque(const core::Vec7& q) const {
  const SimTK::State s = scratch_state(q);
  SimTK::Vector no_mobility_forces, udot(s.getNU(), 0.0), residual;
  matter.calcResidualForceIgnoringConstraints(s, no_mobility_forces, gravity.getBodyForces(s), udot,
                                              residual);
  core::Vec7 out;
  for (std::size_t j = 0; j < kN; ++j) out[static_cast<int>(j)] = residual[u_index[j]];
  return out;
}

std::unique_ptr<PlantEngine> make_simbody_engine(const core::RobotModel& model,
                                                 const Scenario& scenario, double period_s,
                                                 const core::Vec7& q0) {
  return std::make_unique<SimbodyEngine>(model, scenario, period_s, q0);
}

}  // namespace juggler::sim
