#pragma once
// A robot model file shipped in cfg/robots/, read by the project's own loader.
#include <string>

#include "juggler/cfg/config.hpp"
#include "juggler/core/robot_model.hpp"

namespace juggler::testing {

inline core::RobotModel shipped_model(const std::string& name) {
  return cfg::load_robot_model(std::string(JUGGLER_SOURCE_DIR) + "/cfg/robots/" + name + ".yaml");
}

}  // namespace juggler::testing
