// The robot model file schema (cfg/robots/*.yaml). Every key is required.
#include <cmath>
#include <numbers>

#include "juggler/cfg/config.hpp"
#include "juggler/cfg/tree.hpp"

namespace juggler::cfg {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

void read_inertial(Map& m, core::Inertial& body) {
  m.required("mass_kg", body.mass_kg, up_to(1000.0));
  m.required("com_m", body.com_m, closed(-1.0, 1.0));
  m.required("inertia_kgm2", body.principal_inertia_kgm2, up_to(100.0));
  // Principal moments of a real body satisfy the triangle inequality (the plant rejects others).
  const core::Vec3& I = body.principal_inertia_kgm2;
  if (I.x() + I.y() < I.z() || I.y() + I.z() < I.x() || I.z() + I.x() < I.y()) {
    fail(m.where("inertia_kgm2"), m.path_of("inertia_kgm2"),
         "expected principal moments with each at most the sum of the other two, got [" +
             number_text(I.x()) + ", " + number_text(I.y()) + ", " + number_text(I.z()) + "]");
  }
}

void read_joint(Map& m, core::Joint& joint) {
  std::string name;  // documents the file; the core numbers joints
  m.required("name", name);
  m.required("origin_xyz_m", joint.origin_xyz_m, closed(-2.0, 2.0));
  m.required("origin_rpy_rad", joint.origin_rpy_rad,
             closed(-2 * std::numbers::pi, 2 * std::numbers::pi));
  m.required("axis", joint.axis, closed(-1.0, 1.0));
  if (std::abs(joint.axis.norm() - 1.0) > 1e-6) {
    fail(m.where("axis"), m.path_of("axis"),
         "expected a unit vector, got one of length " + number_text(joint.axis.norm()));
  }
  double limit_deg = 0.0;
  m.required("position_limit_deg", limit_deg, up_to(180.0));
  joint.q_min_rad = -limit_deg * kRadPerDeg;
  joint.q_max_rad = limit_deg * kRadPerDeg;
  double velocity_deg_s = 0.0;
  m.required("velocity_limit_deg_s", velocity_deg_s, up_to(1000.0));
  joint.qd_max_rad_s = velocity_deg_s * kRadPerDeg;
  m.required("acceleration_limit_rad_s2", joint.qdd_max_rad_s2, up_to(1000.0));
  m.renamed("torque_limit_nm", "torque_limit_Nm");  // N m, not nanometres
  m.required("torque_limit_Nm", joint.tau_max_Nm, up_to(10000.0));
  m.optional("armature_kgm2", joint.armature_kgm2, closed(0.0, 100.0));  // 0 if absent
  m.section("link", [&](Map& link) { read_inertial(link, joint.link); });
}

void read_paddle(Map& m, core::Paddle& paddle) {
  m.required("radius_m", paddle.radius_m, up_to(1.0));
  m.required("thickness_m", paddle.thickness_m, up_to(0.1));
  m.required("mass_kg", paddle.mass_kg, up_to(10.0));
  core::Vec3 xyz = core::Vec3::Zero();
  core::Vec3 rpy = core::Vec3::Zero();
  m.required("origin_xyz_m", xyz, closed(-2.0, 2.0));
  m.required("origin_rpy_rad", rpy, closed(-2 * std::numbers::pi, 2 * std::numbers::pi));
  paddle.L7_T_paddle = Eigen::Isometry3d::Identity();
  paddle.L7_T_paddle.linear() = core::rpy_to_matrix(rpy);
  paddle.L7_T_paddle.translation() = xyz;
}

}  // namespace

core::RobotModel load_robot_model(const std::string& model_file) {
  const Tree root = read_yaml(model_file, {model_file, 0}, "model file");
  core::RobotModel model;
  Map m(root, "");
  m.required("name", model.name);
  m.section("base", [&](Map& base) { read_inertial(base, model.base); });
  if (const Tree* joints = m.take("joints", Presence::kRequired)) {
    const auto& items = expect_list(*joints, "joints", model.joints.size(), "joints");
    for (std::size_t i = 0; i < items.size(); ++i) {
      Map joint(items[i], "joints[" + std::to_string(i) + "]");
      read_joint(joint, model.joints[i]);
      joint.done();
    }
  }
  m.required("flange_offset_m", model.flange_offset_m, closed(0.0, 0.5));
  m.section("paddle", [&](Map& paddle) { read_paddle(paddle, model.paddle); });
  m.required("home_q_rad", model.q_home_rad);
  if (const Tree* v = m.take("intercept_q_rad", Presence::kOptional)) {
    convert(*v, "intercept_q_rad", model.q_intercept_rad, kAnyValue);
    model.has_intercept_posture = true;
  }
  m.done();
  // A pose the file gives: every joint inside its limits.
  const auto check_inside = [&](const char* key, const core::Vec7& q) {
    for (int i = 0; i < core::kJoints; ++i) {
      const core::Joint& joint = model.joints[static_cast<std::size_t>(i)];
      if (q[i] < joint.q_min_rad || q[i] > joint.q_max_rad) {
        fail(m.where(key), std::string(key) + "[" + std::to_string(i) + "]",
             "expected a number inside the joint's limits [" + number_text(joint.q_min_rad) + ", " +
                 number_text(joint.q_max_rad) + "], got " + number_text(q[i]));
      }
    }
  };
  check_inside("home_q_rad", model.q_home_rad);
  if (model.has_intercept_posture) check_inside("intercept_q_rad", model.q_intercept_rad);
  return model;
}

}  // namespace juggler::cfg
