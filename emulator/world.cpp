#include "emulator/world.hpp"

#include <stdexcept>
#include <string>

namespace juggler::emu {

World::World(const core::RobotModel& model, const sim::Scenario& scenario, hal::Nanos period_ns,
             const core::Vec7& q0_rad)
    : plant_(model, scenario, hal::to_seconds(period_ns), q0_rad),
      camera_(scenario.camera, scenario.seed, clock_) {
  camera_.on_step(0, plant_.truth().ball_position_m);
}

void World::step(const core::Vec7& q_cmd_rad) {
  plant_.set_command(q_cmd_rad);
  if (!plant_.step()) {
    throw std::runtime_error(std::string("plant fault ") + sim::to_string(plant_.fault()) + ": " +
                             plant_.fault_detail());
  }
  clock_.set(plant_.time_ns());
  camera_.on_step(plant_.time_ns(), plant_.truth().ball_position_m);
}

}  // namespace juggler::emu
