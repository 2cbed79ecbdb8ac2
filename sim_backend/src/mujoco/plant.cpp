// The MuJoCo engine of the plant (plant.hpp): the model generated from the robot model file and
// the `sim:` section (mjcf.cpp), stepped with mj_step1/mj_step2 so that the shared joint servo
// reads the state it acts on, MuJoCo's own contact between the ball and the paddle disk, drag
// as an applied force. Nothing here allocates after construction: mj_step works in mjData's
// arena, and the scratch vectors are sized once.
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "../plant_engine.hpp"
#include "mjcf.hpp"

namespace juggler::sim {
namespace {

constexpr std::size_t kN = kArmJoints;

/// Toward the paddle each step covers at most this fraction of the gap at the closing speed, and
/// is never shorter than this fraction of the contact step.
constexpr double kApproachGapFraction = 0.5;
constexpr double kApproachStepFraction = 0.1;
/// Added to the closing speed: what the paddle can gain toward the ball within a servo tick
/// (100 m/s^2 for 1 ms, several times the arm's paddle acceleration).
constexpr double kClosingMargin_mps = 0.1;

struct WarningFault {
  PlantFault fault;
  const char* detail;
};

/// What each of MuJoCo 2.2.2's warnings means for the plant.
constexpr std::array<WarningFault, mjNWARNING> kWarningFaults{{
    {PlantFault::kSingularInertia, "MuJoCo warned: (near) singular inertia matrix"},
    {PlantFault::kContactOverflow, "MuJoCo warned: too many contacts in the contact list"},
    {PlantFault::kConstraintOverflow, "MuJoCo warned: too many constraints"},
    {PlantFault::kEngineError, "MuJoCo warned: too many visual geoms"},
    {PlantFault::kBadPosition, "MuJoCo warned: bad number in qpos, and reset its data"},
    {PlantFault::kBadVelocity, "MuJoCo warned: bad number in qvel, and reset its data"},
    {PlantFault::kBadAcceleration, "MuJoCo warned: bad number in qacc, and reset its data"},
    {PlantFault::kBadControl, "MuJoCo warned: bad number in ctrl"},
}};

int id_of(const mjModel* m, int type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0)
    throw std::logic_error(std::string("sim::Plant: the generated MuJoCo model lacks ") + name);
  return id;
}

class MujocoEngine final : public PlantEngine {
 public:
  MujocoEngine(const core::RobotModel& model, const Scenario& scenario, double period_s,
               const core::Vec7& q_initial_rad);

  PlantFault advance(const ServoSegment& seg, double period_s,
                     const char*& detail) noexcept override;
  void reset_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& v) override;
  void read(EngineOutputs& out) const noexcept override;
  [[nodiscard]] PlantStats stats() const noexcept override { return stats_; }
  [[nodiscard]] ContactParams contact_params() const noexcept override { return contact_params_; }
  [[nodiscard]] bool allocates_in_step() const noexcept override { return false; }
  [[nodiscard]] core::PaddleKinematics paddle_kinematics(const core::Vec7& q) const override;
  [[nodiscard]] Eigen::Matrix<double, core::kJoints, core::kJoints> mass_matrix(
      const core::Vec7& q) const override;
  [[nodiscard]] core::Vec7 holding_torque(const core::Vec7& q) const override;

 private:
  /// Fresh data with the arm at rest at q and the position and velocity stages computed.
  [[nodiscard]] mujoco::DataPtr scratch_data(const core::Vec7& q) const;
  /// The servo's torques for the state now (mjData at stage 1: mass matrix, with the armature,
  /// and bias forces computed), clamped, into qfrc_applied and tau_drive_.
  void servo_torques(const ServoSegment& seg, double t_s) noexcept;
  void apply_drag() noexcept;
  /// The contact state now in the shared geometry, from mjData at stage 1.
  [[nodiscard]] RelativeContact contact_now() const noexcept;
  [[nodiscard]] bool touching() const noexcept;
  /// An upper bound on how fast the ball and the paddle close in within a tick (m/s, > 0), from
  /// their approach speed along the contact normal now.
  [[nodiscard]] double closing_speed_bound(double approach_speed_mps) const noexcept;
  void sample_hits(double t_s) noexcept;
  /// The first MuJoCo warning raised since the last call, or nullptr.
  [[nodiscard]] const WarningFault* new_warning() noexcept;

  mujoco::ModelPtr model_;
  mujoco::DataPtr data_;
  std::array<int, kN> arm_qpos_{};
  std::array<int, kN> arm_dof_{};
  int ball_qpos_ = 0;
  int ball_dof_ = 0;
  int ball_body_ = 0;
  int paddle_site_ = 0;
  std::vector<mjtNum> udot_;  // scratch, nv
  std::vector<mjtNum> m_udot_;
  ServoLaw law_;
  std::array<double, kN> tau_drive_{};
  double drag_nspm_ = 0.0;
  double ball_radius_m_ = 0.0;
  core::Paddle paddle_;
  double contact_step_s_ = 0.0;       // while the ball touches the paddle
  double approach_step_min_s_ = 0.0;  // the smallest step toward it
  std::array<int, mjNWARNING> warnings_seen_{};
  double t_now_s_ = 0.0;  // plant time of the state in mjData
  ContactParams contact_params_;
  PlantStats stats_;
};

MujocoEngine::MujocoEngine(const core::RobotModel& model, const Scenario& scenario, double period_s,
                           const core::Vec7& q_initial_rad)
    : PlantEngine(scenario.plant.hit_debounce_s),
      law_(ServoLaw::from(model, scenario.plant, period_s)),
      paddle_(model.paddle) {
  const double tick_s = period_s / law_.ticks_per_period;
  model_ = mujoco::load(mujoco::generate(model, scenario, tick_s));
  mjModel* m = model_.get();
  data_.reset(mj_makeData(m));
  if (!data_) throw std::invalid_argument("sim::Plant: MuJoCo could not allocate its data");
  for (std::size_t j = 0; j < kN; ++j) {
    const int joint = id_of(m, mjOBJ_JOINT, mujoco::joint_name(j).c_str());
    arm_qpos_[j] = m->jnt_qposadr[joint];
    arm_dof_[j] = m->jnt_dofadr[joint];
  }
  const int ball_x = id_of(m, mjOBJ_JOINT, mujoco::kBallJoints[0]);
  ball_qpos_ = m->jnt_qposadr[ball_x];
  ball_dof_ = m->jnt_dofadr[ball_x];
  ball_body_ = id_of(m, mjOBJ_BODY, mujoco::kBallBody);
  paddle_site_ = id_of(m, mjOBJ_SITE, mujoco::kPaddleSite);
  udot_.assign(static_cast<std::size_t>(m->nv), 0.0);
  m_udot_.assign(static_cast<std::size_t>(m->nv), 0.0);

  const BallParams& b = scenario.ball;
  drag_nspm_ = drag_per_m(b) * b.mass_kg;  // F = -drag_nspm |v| v
  ball_radius_m_ = b.radius_m;
  const mujoco::ContactModel contact = mujoco::contact_model(scenario);
  contact_step_s_ = std::min(tick_s, contact.half_period_s / scenario.plant.contact_steps);
  approach_step_min_s_ = kApproachStepFraction * contact_step_s_;
  contact_params_.stiffness_npm = scenario.plant.contact_stiffness_npm;
  contact_params_.damping_ratio = contact.damping_ratio;
  contact_params_.solref[0] = -contact.stiffness_per_kg;
  contact_params_.solref[1] = -contact.damping_per_kg;
  const double solimp[5] = {contact.impedance, contact.impedance, 0.001, 0.5, 2.0};
  std::copy(std::begin(solimp), std::end(solimp), std::begin(contact_params_.solimp));
  contact_params_.contact_step_s = contact_step_s_;

  mjData* d = data_.get();
  for (std::size_t j = 0; j < kN; ++j) {
    d->qpos[arm_qpos_[j]] = q_initial_rad[static_cast<int>(j)];
    d->qvel[arm_dof_[j]] = 0.0;
  }
  for (int i = 0; i < 3; ++i) {
    d->qpos[ball_qpos_ + i] = b.start_position_m[i];
    d->qvel[ball_dof_ + i] = b.start_velocity_mps[i];
  }
  mj_step1(m, d);
  ServoSegment hold;
  for (std::size_t j = 0; j < kN; ++j) hold.q0[j] = q_initial_rad[static_cast<int>(j)];
  servo_torques(hold, 0.0);  // the torque that holds the initial pose, reported at t = 0
  if (const WarningFault* w = new_warning()) {
    throw std::invalid_argument(std::string("sim::Plant: at the initial state ") + w->detail);
  }
  sample_hits(0.0);
}

void MujocoEngine::servo_torques(const ServoSegment& seg, double t_s) noexcept {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  std::fill(udot_.begin(), udot_.end(), 0.0);
  for (std::size_t j = 0; j < kN; ++j) {
    udot_[static_cast<std::size_t>(arm_dof_[j])] =
        law_.acceleration(seg, j, t_s, d->qpos[arm_qpos_[j]], d->qvel[arm_dof_[j]]);
  }
  // Inverse dynamics: M qdd + bias (Coriolis and gravity); MuJoCo's M holds the armature, so
  // the drive's torque includes its rotor's A qdd, as in the Simbody plant.
  mj_mulM(m, d, m_udot_.data(), udot_.data());
  for (int i = 0; i < m->nv; ++i) d->qfrc_applied[i] = 0.0;
  for (std::size_t j = 0; j < kN; ++j) {
    const int dof = arm_dof_[j];
    const double needed = m_udot_[static_cast<std::size_t>(dof)] + d->qfrc_bias[dof];
    tau_drive_[j] = std::clamp(needed, -law_.tau_max[j], law_.tau_max[j]);
    d->qfrc_applied[dof] = tau_drive_[j];
  }
}

void MujocoEngine::apply_drag() noexcept {
  mjData* d = data_.get();
  const Eigen::Map<const Eigen::Vector3d> v(d->qvel + ball_dof_);
  const Eigen::Vector3d f = -drag_nspm_ * v.norm() * v;
  mjtNum* xfrc = d->xfrc_applied + 6 * ball_body_;
  for (int i = 0; i < 3; ++i) {
    xfrc[i] = f[i];     // force at the ball's centre of mass, world frame
    xfrc[3 + i] = 0.0;  // no torque
  }
}

RelativeContact MujocoEngine::contact_now() const noexcept {
  EngineOutputs o;
  read(o);
  return relative_contact(o.ball_p, o.ball_v, o.W_T_paddle, o.paddle_v, o.paddle_w, ball_radius_m_,
                          paddle_);
}

double MujocoEngine::closing_speed_bound(double approach_speed_mps) const noexcept {
  double paddle_v[6];  // (angular, linear)
  mj_objectVelocity(model_.get(), data_.get(), mjOBJ_SITE, paddle_site_, paddle_v, 0);
  // The nearest point can change as the paddle turns: its rim moves by at most |w| (R + r).
  const double turning =
      Eigen::Map<const Eigen::Vector3d>(paddle_v).norm() * (paddle_.radius_m + ball_radius_m_);
  return std::max(0.0, approach_speed_mps) + turning + kClosingMargin_mps;
}

bool MujocoEngine::touching() const noexcept {
  // The pair is the model's only collision, and with margin 0 MuJoCo lists it only while the
  // geoms overlap.
  const mjData* d = data_.get();
  return d->ncon > 0 && d->contact[0].dist < 0.0;
}

void MujocoEngine::sample_hits(double t_s) noexcept {
  const RelativeContact c = contact_now();
  const bool touch = touching();
  const double penetration = touch ? -data_->contact[0].dist : c.disk.penetration_m;
  hits.sample(t_s, penetration, c.approach_speed_mps, touch);
}

const WarningFault* MujocoEngine::new_warning() noexcept {
  const mjData* d = data_.get();
  const WarningFault* first = nullptr;
  for (std::size_t i = 0; i < warnings_seen_.size(); ++i) {
    if (d->warning[i].number != warnings_seen_[i] && first == nullptr) first = &kWarningFaults[i];
    warnings_seen_[i] = d->warning[i].number;
  }
  return first;
}

PlantFault MujocoEngine::advance(const ServoSegment& seg, double period_s,
                                 const char*& detail) noexcept {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  const int ticks = law_.ticks_per_period;
  try {
    for (int tick = 0; tick < ticks; ++tick) {
      const double t0 = seg.t0_s + period_s * static_cast<double>(tick) / ticks;
      const double t1 = tick + 1 == ticks
                            ? seg.t0_s + period_s
                            : seg.t0_s + period_s * static_cast<double>(tick + 1) / ticks;
      servo_torques(seg, t0);
      // Steps: one per tick while the ball is far; toward the paddle, each covers at most half
      // of the gap at the closing speed bound, down to a tenth of the contact step, so that the
      // ball meets the paddle at most that deep; the contact step while they touch.
      int substeps = 0;
      double t = t0;
      while (t < t1) {
        const double remaining = t1 - t;
        double h = remaining;
        if (touching()) {
          h = contact_step_s_;
        } else {
          const RelativeContact c = contact_now();
          const double gap = std::max(0.0, -c.disk.penetration_m);
          h = std::max(approach_step_min_s_,
                       kApproachGapFraction * gap / closing_speed_bound(c.approach_speed_mps));
        }
        if (h >= remaining - 0.5 * approach_step_min_s_) h = remaining;
        m->opt.timestep = h;
        apply_drag();
        mj_step2(m, d);
        mj_step1(m, d);  // the new state's kinematics, collision, mass matrix and bias
        ++stats_.internal_steps;
        ++substeps;
        if (const WarningFault* w = new_warning()) {
          detail = w->detail;
          return w->fault;
        }
        t = h == remaining ? t1 : t + h;
        t_now_s_ = t;
        sample_hits(t_now_s_);
      }
      const bool near = substeps > 1;
      if (near) {
        ++stats_.contact_ticks;
      } else if (hits.in_contact()) {
        ++stats_.coarse_contact_ticks;
      }
    }
  } catch (const std::exception&) {
    detail = "MuJoCo raised an error inside a step";
    return PlantFault::kEngineError;
  }
  stats_.attempted_steps = stats_.internal_steps;
  stats_.realizations = stats_.internal_steps;
  return PlantFault::kNone;
}

void MujocoEngine::reset_ball(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  mjData* d = data_.get();
  for (int i = 0; i < 3; ++i) {
    d->qpos[ball_qpos_ + i] = p[i];
    d->qvel[ball_dof_ + i] = v[i];
  }
  mj_step1(model_.get(), d);
  hits.restart();
  sample_hits(t_now_s_);
}

namespace {

// A site's pose in the world frame (MuJoCo keeps its rotation row-major).
Eigen::Isometry3d site_pose(const mjData* d, int site) noexcept {
  const mjtNum* R = d->site_xmat + 9 * site;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = R[3 * r + c];
    T.translation()(r) = d->site_xpos[3 * site + r];
  }
  return T;
}

}  // namespace

void MujocoEngine::read(EngineOutputs& out) const noexcept {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  for (std::size_t j = 0; j < kN; ++j) {
    const int i = static_cast<int>(j);
    out.q[i] = d->qpos[arm_qpos_[j]];
    out.qdot[i] = d->qvel[arm_dof_[j]];
    out.tau_drive[i] = tau_drive_[j];
  }
  for (int i = 0; i < 3; ++i) {
    out.ball_p[i] = d->qpos[ball_qpos_ + i];
    out.ball_v[i] = d->qvel[ball_dof_ + i];
  }
  out.W_T_paddle = site_pose(d, paddle_site_);
  mjtNum vel[6];  // (angular, linear), world frame
  mj_objectVelocity(m, d, mjOBJ_SITE, paddle_site_, vel, 0);
  out.paddle_w = Eigen::Vector3d(vel[0], vel[1], vel[2]);
  out.paddle_v = Eigen::Vector3d(vel[3], vel[4], vel[5]);
}

core::PaddleKinematics MujocoEngine::paddle_kinematics(const core::Vec7& q) const {
  const mjModel* m = model_.get();
  mujoco::DataPtr scratch(mj_makeData(m));
  mjData* d = scratch.get();
  for (std::size_t j = 0; j < kN; ++j) d->qpos[arm_qpos_[j]] = q[static_cast<int>(j)];
  mj_kinematics(m, d);
  mj_comPos(m, d);
  std::vector<mjtNum> jacp(static_cast<std::size_t>(3 * m->nv));
  std::vector<mjtNum> jacr(static_cast<std::size_t>(3 * m->nv));
  mj_jacSite(m, d, jacp.data(), jacr.data(), paddle_site_);
  core::PaddleKinematics out;
  out.W_T_paddle = site_pose(d, paddle_site_);
  for (std::size_t j = 0; j < kN; ++j) {
    const auto col = static_cast<std::size_t>(arm_dof_[j]);
    for (std::size_t r = 0; r < 3; ++r) {
      const std::size_t at = r * static_cast<std::size_t>(m->nv) + col;
      out.J(static_cast<int>(r), static_cast<int>(j)) = jacp[at];
      out.J(static_cast<int>(3 + r), static_cast<int>(j)) = jacr[at];
    }
  }
  return out;
}

mujoco::DataPtr MujocoEngine::scratch_data(const core::Vec7& q) const {
  const mjModel* m = model_.get();
  mujoco::DataPtr scratch(mj_makeData(m));
  mjData* d = scratch.get();
  for (std::size_t j = 0; j < kN; ++j) d->qpos[arm_qpos_[j]] = q[static_cast<int>(j)];
  mj_fwdPosition(m, d);
  mj_fwdVelocity(m, d);
  return scratch;
}

Eigen::Matrix<double, core::kJoints, core::kJoints> MujocoEngine::mass_matrix(
    const core::Vec7& q) const {
  const mjModel* m = model_.get();
  const mujoco::DataPtr d = scratch_data(q);
  std::vector<mjtNum> full(static_cast<std::size_t>(m->nv * m->nv));
  mj_fullM(m, full.data(), d->qM);
  Eigen::Matrix<double, core::kJoints, core::kJoints> out;
  for (std::size_t r = 0; r < kN; ++r) {
    for (std::size_t c = 0; c < kN; ++c) {
      out(static_cast<int>(r), static_cast<int>(c)) =
          full[static_cast<std::size_t>(arm_dof_[r] * m->nv + arm_dof_[c])];
    }
  }
  return out;
}

core::Vec7 MujocoEngine::holding_torque(const core::Vec7& q) const {
  const mujoco::DataPtr d = scratch_data(q);
  core::Vec7 out;
  for (std::size_t j = 0; j < kN; ++j) out[static_cast<int>(j)] = d->qfrc_bias[arm_dof_[j]];
  return out;
}

}  // namespace

std::unique_ptr<PlantEngine> make_mujoco_engine(const core::RobotModel& model,
                                                const Scenario& scenario, double period_s,
                                                const core::Vec7& q0) {
  try {
    return std::make_unique<MujocoEngine>(model, scenario, period_s, q0);
  } catch (const mujoco::Rejected& e) {
    throw std::invalid_argument(e.what());
  }
}

std::optional<ModelRejection> check_mujoco_model(const core::RobotModel& model,
                                                 const Scenario& scenario, double period_s) {
  try {
    (void)mujoco::load(mujoco::generate(model, scenario, period_s));
  } catch (const mujoco::Rejected& e) {
    return ModelRejection{e.key(), e.message()};
  }
  return std::nullopt;
}

}  // namespace juggler::sim
