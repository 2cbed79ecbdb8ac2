#include "juggler/posture/capacity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <vector>

namespace juggler::posture {
namespace {

constexpr int kN = core::kJoints;

/// Adds a body of `mass_kg` with its centre at `com_W` and inertia `I_W` about it (world axes),
/// carried by joints 0..`link`, to M and to the holding torque.
void add_body(const std::array<core::Vec3, kN>& axis_W, const std::array<core::Vec3, kN>& origin_W,
              int link, double mass_kg, const core::Vec3& com_W, const core::Mat3& I_W,
              double gravity_mps2, Dynamics& out) {
  Eigen::Matrix<double, 3, kN> Jv = Eigen::Matrix<double, 3, kN>::Zero();
  Eigen::Matrix<double, 3, kN> Jw = Eigen::Matrix<double, 3, kN>::Zero();
  for (int j = 0; j <= link; ++j) {
    const auto k = static_cast<std::size_t>(j);
    Jv.col(j) = axis_W[k].cross(com_W - origin_W[k]);
    Jw.col(j) = axis_W[k];
  }
  out.M += mass_kg * Jv.transpose() * Jv + Jw.transpose() * I_W * Jw;
  out.holding_torque_Nm += Jv.transpose() * core::Vec3(0.0, 0.0, mass_kg * gravity_mps2);
}

/// "A<j+1> <kind>" (built char by char: GCC 12's -Wrestrict misfires on a concatenation).
std::string row_name(int j, const char* kind) {
  std::string name = "A";
  name += static_cast<char>('1' + j);
  name += ' ';
  name += kind;
  return name;
}

/// Task rows of the core's IK: paddle x, y, z and the tilts (angular x, y).
Eigen::Matrix<double, 5, kN> task_rows(const core::Jacobian& J) { return J.topRows<5>(); }

/// Joint motions that move the paddle up at unit rate with the task rows `Jt` (x, y, z first)
/// otherwise held: columns y0 (the minimum-norm one, the rate a's) then the nullspace N.
Eigen::MatrixXd stroke_basis(const Eigen::Matrix<double, Eigen::Dynamic, kN>& Jt,
                             const Eigen::VectorXd& direction) {
  const Vec7 y0 = Jt.transpose() * (Jt * Jt.transpose()).ldlt().solve(direction);
  const Eigen::MatrixXd N =
      Eigen::FullPivLU<Eigen::Matrix<double, Eigen::Dynamic, kN>>(Jt).kernel();
  Eigen::MatrixXd basis(kN, 1 + N.cols());
  basis.col(0) = y0;
  basis.rightCols(N.cols()) = N;
  return basis;
}

/// The stroke's program over x = (a, z), qdd = basis x: A x <= b with the joint acceleration box
/// (rows 0..2 kN - 1) and, if asked, the torque rows against gravity. `feasible` is false when
/// gravity alone exceeds a torque limit.
struct Program {
  bool feasible = false;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  std::vector<std::string> names;
};
Program stroke_program(const core::RobotModel& model, const Dynamics& dyn,
                       const Eigen::MatrixXd& basis, bool torque_rows) {
  const int rows = torque_rows ? 4 * kN : 2 * kN;
  Program out;
  out.A.resize(rows, basis.cols());
  out.b.resize(rows);
  out.names.resize(static_cast<std::size_t>(rows));
  for (int j = 0; j < kN; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const core::Joint& joint = model.joints[i];
    out.A.row(2 * j) = basis.row(j);
    out.A.row(2 * j + 1) = -basis.row(j);
    out.b[2 * j] = out.b[2 * j + 1] = joint.qdd_max_rad_s2;
    out.names[2 * i] = out.names[2 * i + 1] = row_name(j, "qdd");
    if (!torque_rows) continue;
    const double g = dyn.holding_torque_Nm[j];
    if (std::abs(g) > joint.tau_max_Nm) return out;
    const Eigen::RowVectorXd row = dyn.M.row(j) * basis;
    out.A.row(2 * kN + 2 * j) = row;
    out.A.row(2 * kN + 2 * j + 1) = -row;
    out.b[2 * kN + 2 * j] = joint.tau_max_Nm - g;
    out.b[2 * kN + 2 * j + 1] = joint.tau_max_Nm + g;
    out.names[2 * kN + 2 * i] = out.names[2 * kN + 2 * i + 1] = row_name(j, "tau");
  }
  out.feasible = true;
  return out;
}

/// The tight rows of `A x <= b` at `x`, named.
std::string tight_rows(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x,
                       const std::vector<std::string>& names) {
  std::string out;
  const Eigen::VectorXd slack = b - A * x;
  for (Eigen::Index i = 0; i < slack.size(); ++i) {
    if (slack[i] > 1e-7 * (1.0 + std::abs(b[i]))) continue;
    const std::string& name = names[static_cast<std::size_t>(i)];
    if (out.find(name) != std::string::npos) continue;
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

}  // namespace

Dynamics rigid_body_dynamics(const core::RobotModel& model, const core::Kinematics& kin,
                             const Vec7& q_rad) {
  constexpr double kGravity = 9.81;
  std::array<core::Vec3, kN> axis_W{}, origin_W{};
  std::array<Eigen::Isometry3d, kN> T{};
  for (int j = 0; j < kN; ++j) {
    const auto k = static_cast<std::size_t>(j);
    T[k] = kin.link_pose(q_rad, j + 1);
    axis_W[k] = T[k].linear() * model.joints[k].axis.normalized();
    origin_W[k] = T[k].translation();
  }
  Dynamics out;
  for (int j = 0; j < kN; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const core::Inertial& link = model.joints[k].link;
    const core::Mat3 R = T[k].linear();
    add_body(axis_W, origin_W, j, link.mass_kg, T[k] * link.com_m,
             R * link.principal_inertia_kgm2.asDiagonal() * R.transpose(), kGravity, out);
  }
  // The paddle disk, welded to link 7.
  const core::Paddle& p = model.paddle;
  const double r = p.radius_m, t = p.thickness_m, m = p.mass_kg;
  const core::Vec3 I_disk(m * (3 * r * r + t * t) / 12.0, m * (3 * r * r + t * t) / 12.0,
                          m * r * r / 2.0);
  const Eigen::Isometry3d W_T_paddle = T[kN - 1] * p.L7_T_paddle;
  const core::Mat3 R = W_T_paddle.linear();
  add_body(axis_W, origin_W, kN - 1, m, W_T_paddle.translation(),
           R * I_disk.asDiagonal() * R.transpose(), kGravity, out);
  for (int j = 0; j < kN; ++j)
    out.M(j, j) += model.joints[static_cast<std::size_t>(j)].armature_kgm2;
  return out;
}

LpResult maximise(const Eigen::VectorXd& c, const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
  // x = u - w, u, w >= 0; slacks s = b - A x >= 0 form the first basis (b >= 0).
  const Eigen::Index m = A.rows(), n = A.cols(), cols = 2 * n + m;
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m + 1, cols + 1);
  T.block(0, 0, m, n) = A;
  T.block(0, n, m, n) = -A;
  T.block(0, 2 * n, m, m).setIdentity();
  T.block(0, cols, m, 1) = b;
  T.block(m, 0, 1, n) = -c.transpose();
  T.block(m, n, 1, n) = c.transpose();
  std::vector<Eigen::Index> basis(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) basis[static_cast<std::size_t>(i)] = 2 * n + i;
  constexpr double kEps = 1e-12;
  LpResult out;
  for (int iteration = 0; iteration < 10000; ++iteration) {
    Eigen::Index enter = -1;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (T(m, j) < -kEps) {
        enter = j;  // Bland: the lowest index that improves
        break;
      }
    }
    if (enter < 0) break;
    Eigen::Index leave = -1;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < m; ++i) {
      if (T(i, enter) <= kEps) continue;
      const double ratio = T(i, cols) / T(i, enter);
      if (ratio < best - kEps ||
          (ratio < best + kEps && leave >= 0 &&
           basis[static_cast<std::size_t>(i)] < basis[static_cast<std::size_t>(leave)])) {
        best = ratio;
        leave = i;
      }
    }
    if (leave < 0) return out;  // unbounded
    T.row(leave) /= T(leave, enter);
    for (Eigen::Index i = 0; i <= m; ++i) {
      if (i != leave && T(i, enter) != 0.0) T.row(i) -= T(i, enter) * T.row(leave);
    }
    basis[static_cast<std::size_t>(leave)] = enter;
  }
  out.ok = true;
  out.x = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < m; ++i) {
    const Eigen::Index j = basis[static_cast<std::size_t>(i)];
    if (j < n) out.x[j] += T(i, cols);
    if (j >= n && j < 2 * n) out.x[j - n] -= T(i, cols);
  }
  out.value = c.dot(out.x);
  return out;
}

Capacity vertical_capacity(const core::RobotModel& model, const core::Kinematics& kin,
                           const Vec7& q_rad, const CapacityOptions& options) {
  core::PaddleKinematics pk;
  kin.paddle(q_rad, pk);
  const Eigen::Matrix<double, 5, kN> J5 = task_rows(pk.J);
  // The task direction whose rate is maximised (the vertical stroke by default), unit length.
  const Eigen::Matrix<double, 5, 1> unit_z = options.task_direction.normalized();
  const Eigen::MatrixXd held = stroke_basis(J5, unit_z);
  const Dynamics dyn = rigid_body_dynamics(model, kin, q_rad);
  Capacity out;
  const Program box_and_torque = stroke_program(model, dyn, held, options.torque_rows);
  if (!box_and_torque.feasible) return out;  // gravity alone exceeds a torque limit

  // The tilt lever: only x, y and z held, the tilt rows bounded by the cap (or left out).
  const double cap = options.tilt_accel_max_rad_s2;
  const bool tilts_free = cap > 0.0;
  const Eigen::MatrixXd basis =
      tilts_free ? stroke_basis(J5.topRows<3>(), unit_z.head<3>().normalized()) : held;
  Program program =
      tilts_free ? stroke_program(model, dyn, basis, options.torque_rows) : box_and_torque;
  if (tilts_free && std::isfinite(cap)) {
    const Eigen::MatrixXd tilt = pk.J.middleRows<2>(3) * basis;
    const Eigen::Index rows = program.A.rows();
    program.A.conservativeResize(rows + 4, Eigen::NoChange);
    program.b.conservativeResize(rows + 4);
    for (int axis = 0; axis < 2; ++axis) {
      program.A.row(rows + 2 * axis) = tilt.row(axis);
      program.A.row(rows + 2 * axis + 1) = -tilt.row(axis);
      program.b[rows + 2 * axis] = program.b[rows + 2 * axis + 1] = cap;
      const char* name = axis == 0 ? "tilt x acc" : "tilt y acc";
      program.names.insert(program.names.end(), 2, name);
    }
  }
  const Eigen::MatrixXd& A = program.A;
  const Eigen::VectorXd& b = program.b;
  Eigen::VectorXd c = Eigen::VectorXd::Zero(basis.cols());
  c[0] = 1.0;
  const LpResult up = maximise(c, A, b);
  const LpResult down = maximise(-c, A, b);
  if (!up.ok || !down.ok) return out;
  out.feasible = true;
  out.up_mps2 = up.value;
  out.down_mps2 = down.value;
  out.a_mps2 = std::min(up.value, down.value);
  out.binding = up.value <= down.value ? tight_rows(A, b, up.x, program.names)
                                       : tight_rows(A, b, down.x, program.names);
  const LpResult& side = up.value <= down.value ? up : down;
  out.direction = basis * side.x / side.x[0];
  out.tilt_direction = pk.J.middleRows<2>(3) * out.direction;
  if (!tilts_free) out.tilt_direction.setZero();  // rounding

  Vec7 qdd_max, qd_max;
  for (int j = 0; j < kN; ++j) {
    qdd_max[j] = model.joints[static_cast<std::size_t>(j)].qdd_max_rad_s2;
    qd_max[j] = model.joints[static_cast<std::size_t>(j)].qd_max_rad_s;
  }
  const Vec7 y0 = held.col(0);
  out.minimum_norm_mps2 = 1.0 / (y0.array() / qdd_max.array()).abs().maxCoeff();
  const Eigen::Matrix<double, kN, kN> W = qdd_max.array().square().matrix().asDiagonal();
  const Vec7 yw = W * J5.transpose() * (J5 * W * J5.transpose()).ldlt().solve(unit_z);
  out.limit_weighted_mps2 = 1.0 / (yw.array() / qdd_max.array()).abs().maxCoeff();

  // Speed: the held task's motions (the box rows of its program) inside the joint speed box.
  const Eigen::VectorXd bv = qd_max.replicate(1, 2).transpose().reshaped();
  Eigen::VectorXd c_held = Eigen::VectorXd::Zero(held.cols());
  c_held[0] = 1.0;
  const LpResult v = maximise(c_held, box_and_torque.A.topRows(2 * kN), bv);
  out.velocity_mps = v.ok ? v.value : 0.0;

  const Eigen::Matrix<double, 1, kN> Jz = pk.J.row(2);
  out.effective_mass_kg = 1.0 / (Jz * dyn.M.ldlt().solve(Jz.transpose()))(0, 0);
  return out;
}

double restitution_floor(double a_mps2, double gravity_mps2) noexcept {
  return (2.0 * gravity_mps2 - a_mps2) / (2.0 * gravity_mps2 + a_mps2);
}

}  // namespace juggler::posture
