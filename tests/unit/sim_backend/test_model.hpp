#pragma once
// Reads cfg/robots/<name>.yaml into a core::RobotModel for the sim_backend tests, without the
// config loader (tests switch to cfg::load_robot_model once it exists; it fills the same struct).
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "juggler/core/robot_model.hpp"

namespace juggler::sim::test {

inline core::Vec3 vec3(const YAML::Node& n) {
  return {n[0].as<double>(), n[1].as<double>(), n[2].as<double>()};
}

inline core::RobotModel load_model(const std::string& name) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const YAML::Node root =
      YAML::LoadFile(std::string(JUGGLER_SOURCE_DIR) + "/cfg/robots/" + name + ".yaml");
  core::RobotModel m;
  m.name = root["name"].as<std::string>();
  m.base.mass_kg = root["base"]["mass_kg"].as<double>();
  m.base.com_m = vec3(root["base"]["com_m"]);
  m.base.principal_inertia_kgm2 = vec3(root["base"]["inertia_kgm2"]);
  const YAML::Node joints = root["joints"];
  for (std::size_t i = 0; i < m.joints.size(); ++i) {
    const YAML::Node j = joints[i];
    core::Joint& out = m.joints[i];
    out.origin_xyz_m = vec3(j["origin_xyz_m"]);
    out.origin_rpy_rad = vec3(j["origin_rpy_rad"]);
    out.axis = vec3(j["axis"]).normalized();
    const double limit = j["position_limit_deg"].as<double>() * kDeg;
    out.q_min_rad = -limit;
    out.q_max_rad = limit;
    out.qd_max_rad_s = j["velocity_limit_deg_s"].as<double>() * kDeg;
    out.qdd_max_rad_s2 = j["acceleration_limit_rad_s2"].as<double>();
    out.tau_max_nm = j["torque_limit_nm"].as<double>();
    out.link.mass_kg = j["link"]["mass_kg"].as<double>();
    out.link.com_m = vec3(j["link"]["com_m"]);
    out.link.principal_inertia_kgm2 = vec3(j["link"]["inertia_kgm2"]);
  }
  m.flange_offset_m = root["flange_offset_m"].as<double>();
  const YAML::Node p = root["paddle"];
  m.paddle.radius_m = p["radius_m"].as<double>();
  m.paddle.thickness_m = p["thickness_m"].as<double>();
  m.paddle.mass_kg = p["mass_kg"].as<double>();
  m.paddle.L7_T_paddle = Eigen::Isometry3d::Identity();
  m.paddle.L7_T_paddle.linear() = core::rpy_to_matrix(vec3(p["origin_rpy_rad"]));
  m.paddle.L7_T_paddle.translation() = vec3(p["origin_xyz_m"]);
  const YAML::Node home = root["home_q_rad"];
  for (int i = 0; i < core::kJoints; ++i) m.q_home_rad[i] = home[static_cast<std::size_t>(i)].as<double>();
  return m;
}

}  // namespace juggler::sim::test
