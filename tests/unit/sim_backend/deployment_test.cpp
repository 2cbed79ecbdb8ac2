// The sim deployment over each engine: a plant fault reaches the control core as an arm error
// (the arm stops, the run ends) and is named in the deployment's figures and failure line; a
// model MuJoCo rejects is a config error naming the key.
#include "juggler/sim/deployment.hpp"

#include <gtest/gtest.h>

#include <string>

#include "juggler/cfg/config.hpp"
#include "juggler/core/executive.hpp"

namespace juggler::sim {
namespace {

cfg::DeploymentRegistry registry() {
  cfg::DeploymentRegistry r;
  r.add(deployment_entry());
  return r;
}

double figure(const SimDeployment& d, const std::string& key) {
  for (const auto& [k, v] : d.statistics()) {
    if (k == key) return v;
  }
  ADD_FAILURE() << "no figure " << key;
  return -1.0;
}

// MuJoCo resets its data on a bad acceleration and goes on with only a warning. Here a ball shot
// at 1e9 m/s (finite, so MuJoCo's velocity check passes) meets an air drag of 1e17 m/s^2 on the
// next step: the plant faults bad_acceleration, the arm reports an error, the core raises
// arm_error, the run ends, and nothing steps after.
TEST(SimDeployment, AMujocoWarningStopsTheArmAndIsNamed) {
  const cfg::DeploymentRegistry r = registry();
  const cfg::Config c =
      cfg::load_config(JUGGLER_SOURCE_DIR "/cfg/sim.yaml", {"sim.engine=mujoco"}, r);
  SimDeployment deployment(c.robot, cfg::backend_settings<SimSettings>(c));
  core::Executive exec(c.robot, cfg::executive_params(c), deployment.arm(), deployment.ball(),
                       deployment.clock(), nullptr);
  exec.activate();
  for (int k = 0; k < 1500; ++k) ASSERT_EQ(exec.cycle(), core::CycleOutcome::kRunning);
  EXPECT_EQ(exec.mode(), core::Mode::kJuggling);
  EXPECT_TRUE(deployment.fault_lines().empty());
  EXPECT_EQ(figure(deployment, "sim_plant_faults"), 0.0);

  Plant& plant = deployment.world().plant;
  const hal::Nanos t_fault = plant.time_ns() + plant.period_ns();
  plant.reset_ball(plant.truth().ball_position_m, Eigen::Vector3d(1e9, 0.0, 0.0));
  core::CycleOutcome outcome = core::CycleOutcome::kRunning;
  int cycles = 0;
  while (outcome == core::CycleOutcome::kRunning && cycles < 2000) {
    outcome = exec.cycle();
    ++cycles;
  }
  // The failed step is an arm error in the core; the plant is gone, so the arm then shuts down
  // (nothing is left to brake) and the run ends with the fault latched.
  EXPECT_EQ(outcome, core::CycleOutcome::kEnded);
  EXPECT_LE(cycles, 2);
  EXPECT_TRUE(exec.faults().has(core::Fault::kArmError));
  EXPECT_EQ(plant.fault(), PlantFault::kBadAcceleration);
  EXPECT_EQ(plant.fault_time_ns(), t_fault);
  EXPECT_EQ(plant.time_ns(), t_fault - plant.period_ns());  // nothing stepped after
  EXPECT_EQ(figure(deployment, "sim_plant_faults"), 1.0);
  EXPECT_EQ(figure(deployment, "sim_plant_fault_bad_acceleration"), 1.0);
  EXPECT_EQ(figure(deployment, "sim_plant_fault_bad_velocity"), 0.0);
  EXPECT_EQ(figure(deployment, "sim_engine_mujoco"), 1.0);
  const auto lines = deployment.fault_lines();
  ASSERT_EQ(lines.size(), 1u);
  const std::string why = lines[0];
  std::printf("[ failure ] %s (after %d cycles, mode %s)\n", why.c_str(), cycles,
              core::to_string(exec.mode()));
  EXPECT_EQ(why.rfind("sim: plant fault bad_acceleration at 1.500 s (mujoco engine): ", 0), 0u)
      << why;
  EXPECT_NE(why.find("reset its data"), std::string::npos) << why;
}

TEST(SimDeployment, AModelMujocoRejectsIsAConfigErrorNamingTheKey) {
  const std::string fixture =
      JUGGLER_SOURCE_DIR "/tests/unit/sim_backend/fixtures/mujoco_rejects_model.yaml";
  const cfg::DeploymentRegistry r = registry();
  std::string error;
  try {
    (void)cfg::load_config(fixture, {}, r);
  } catch (const cfg::ConfigError& e) {
    error = e.what();
  }
  std::printf("[ check ] %s\n", error.c_str());
  const std::string where = fixture + ":7: robot.model (joint A4 and its link): ";
  EXPECT_EQ(error.rfind(where, 0), 0u) << error;
  EXPECT_NE(error.find("MuJoCo rejects the model generated for sim.engine mujoco: "),
            std::string::npos)
      << error;
  EXPECT_NE(error.find("inertia must have positive eigenvalues"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos);
  // Simbody is not asked (the model file's own checks want masses positive only): the same file
  // with the reference engine loads.
  EXPECT_NO_THROW((void)cfg::load_config(fixture, {"sim.engine=simbody"}, r));
}

}  // namespace
}  // namespace juggler::sim
