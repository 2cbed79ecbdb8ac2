#pragma once
// The MuJoCo model of the plant, generated in memory from the robot model file and the `sim:`
// section (no second hand-written model to keep in step), and loaded through MuJoCo's virtual
// file system. Start-up only: everything here allocates and throws.
#include <mujoco/mujoco.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "juggler/core/robot_model.hpp"
#include "juggler/sim/scenario.hpp"

namespace juggler::sim::mujoco {

/// The ball-paddle contact as MuJoCo's pair parameters. Direct (negative) solref: MuJoCo's
/// constraint then drives the relative normal acceleration to -b v - k x (per unit mass, the
/// reduced mass of ball and paddle), with impedance d = solimp[0] = solimp[1] held constant
/// and close to 1, so the contact is the one-sided spring-damper k x + b v of the Simbody plant,
/// in MuJoCo's own solver. See sim_backend/README.md, "Contact in the two engines".
struct ContactModel {
  double stiffness_per_kg = 0.0;  ///< k / m (1/s^2): the configured stiffness over the ball's mass
  double damping_per_kg = 0.0;    ///< 2 zeta sqrt(k / m) (1/s)
  double damping_ratio = 0.0;     ///< zeta from the restitution (contact.hpp)
  double impedance = 0.9999;      ///< solimp d0 = dmax (MuJoCo's largest)
  double half_period_s = 0.0;     ///< pi / sqrt(k / m): how long an impact lasts
};

/// The contact the scenario asks for.
[[nodiscard]] ContactModel contact_model(const Scenario& scenario) noexcept;

/// A generated MJCF document and, for each element it names, the config key its values came
/// from (to report a model MuJoCo rejects as the key that made it).
struct Mjcf {
  std::string xml;
  std::vector<std::pair<std::string, std::string>> element_keys;  ///< element name -> key
};

/// Names of the generated model's elements the engine looks up.
inline constexpr const char* kBallBody = "ball";
inline constexpr const char* kPaddleSite = "paddle";
inline constexpr const char* kBallJoints[3] = {"ball_x", "ball_y", "ball_z"};
/// Joint i's name (also its link body's): "A1" ... "A7".
[[nodiscard]] std::string joint_name(std::size_t i);

/// The MJCF of the arm (links, frames, axes, limits, armature, inertias; the paddle disk welded
/// to link 7 and lumped into its inertia, as in the Simbody plant), the ball on three slide
/// joints, gravity, and the ball-paddle contact pair (the only collision in the model).
/// `timestep_s` is the model's default step (the engine changes it between steps).
[[nodiscard]] Mjcf generate(const core::RobotModel& model, const Scenario& scenario,
                            double timestep_s);

/// A model MuJoCo would not load: the config key it blames and MuJoCo's message, one line each.
class Rejected : public std::runtime_error {
 public:
  Rejected(std::string key, const std::string& message)
      : std::runtime_error(
            key + ": MuJoCo rejects the model generated for sim.engine mujoco: " + message),
        key_(std::move(key)),
        message_(message) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string key_;
  std::string message_;
};

struct ModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

/// Loads `mjcf` with mj_loadXML from an in-memory virtual file. Throws Rejected.
[[nodiscard]] ModelPtr load(const Mjcf& mjcf);

/// Installs, once per process, MuJoCo's error handler (throws std::runtime_error instead of
/// exiting the process) and its warning handler (keeps the text instead of printing it and
/// writing MUJOCO_LOG.TXT; the plant reads mjData's warning counters).
void install_handlers();

}  // namespace juggler::sim::mujoco
