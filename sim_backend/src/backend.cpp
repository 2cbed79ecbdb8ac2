#include "juggler/sim/backend.hpp"

namespace juggler::sim {

SimBackend::SimBackend(const core::RobotModel& model, const Scenario& scenario, double period_s,
                       double end_s)
    : plant(model, scenario, period_s, model.q_home_rad),
      camera(scenario.camera, scenario.seed, clock),
      arm(plant, clock, &camera, end_s < 0.0 ? hal::Nanos{-1} : hal::to_nanos(end_s)) {}

std::unique_ptr<SimBackend> make_backend(const core::RobotModel& model, const Scenario& scenario,
                                         double period_s, double end_s) {
  return std::make_unique<SimBackend>(model, scenario, period_s, end_s);
}

}  // namespace juggler::sim
