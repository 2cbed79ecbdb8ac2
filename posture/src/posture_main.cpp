// `juggler posture --config FILE`: the search of posture.hpp for the configured robot, axis and
// apex; prints the home pose's figures and the table of the best postures; `--write` puts the
// best into the robot model file as its home pose.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "juggler/common/cli.hpp"
#include "juggler/common/exit_codes.hpp"
#include "juggler/common/files.hpp"
#include "juggler/posture/main.hpp"
#include "juggler/posture/posture.hpp"

namespace juggler::posture {

// `--intercept`: the starts sampled.
constexpr int kInterceptSeeds = 4000;
namespace {

/// The home pose's capacity as the tilt cap grows (docs/posture.md, the tilt lever).
void print_tilt_lever(const core::RobotModel& model, const core::Kinematics& kin,
                      CapacityOptions capacity) {
  std::printf(
      "tilt lever at the home pose, the stroke's centre (x, y held, |tilt acceleration| <= C):\n");
  for (const double cap : {0.0, 2.0, 5.0, 10.0, std::numeric_limits<double>::infinity()}) {
    capacity.tilt_accel_max_rad_s2 = cap;
    const Capacity c = vertical_capacity(model, kin, model.q_home_rad, capacity);
    std::printf(
        "  C = %4.0f rad/s^2: a = %5.2f m/s^2, floor %.3f, tilt per m/s (%.3f, %.3f) rad/s (%s)\n",
        cap, c.a_mps2, restitution_floor(c.a_mps2, capacity.gravity_mps2), c.tilt_direction.x(),
        c.tilt_direction.y(), c.binding.c_str());
  }
}

}  // namespace

int posture_main(int argc, char** argv, const cfg::DeploymentRegistry& deployments) {
  CLI::App cli{
      "juggler posture: the face-up posture over the juggling axis whose stroke has the most "
      "vertical acceleration (docs/posture.md)"};
  std::string config_file, data_dir;
  std::vector<std::string> overrides;
  bool no_torque = false, write = false;
  SearchOptions options;
  cli.add_option("--config", config_file, "config file (YAML): its robot, law.center, apex")
      ->required();
  common::add_set_option(cli, overrides);
  cli.add_option("--data-dir", data_dir, "data directory (robot models ...)");
  cli.add_flag("--no-torque", no_torque,
               "leave the torque rows out: the joint acceleration box alone");
  double margin_deg = 10.0;
  cli.add_option("--margin-deg", margin_deg, "kept from every position limit (deg; default 10)")
      ->check(CLI::Range(0.0, 45.0));
  cli.add_option("--height", options.min_height_m, "lowest paddle height (m)");
  cli.add_option("--max-height", options.max_height_m, "highest paddle height (m)");
  cli.add_option("--min-inward", options.min_inward_mps2,
                 "reject postures with less horizontal acceleration toward the base (m/s^2)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--rows", options.table, "rows of the table")->check(CLI::Range(1, 100));
  double tilt_accel_max = 0.0;
  cli.add_option("--tilt-accel-max", tilt_accel_max,
                 "the tilt lever: free the tilt rows, the paddle's tilt acceleration bounded by "
                 "this (rad/s^2; inf: free; default 0, tilts held); also prints the home pose's "
                 "capacity at 0, 2, 5, 10 and inf")
      ->check(CLI::Range(0.0, std::numeric_limits<double>::infinity()));
  cli.add_flag("--write", write,
               "write the best posture into the robot model file as its home_q_rad");
  std::vector<double> intercept;
  cli.add_option("--intercept", intercept,
                 "X,Y,Z: instead of the search, the face-up posture with the paddle centre at "
                 "(X, Y, Z) m that the arm reaches soonest from rest at home (each joint at its "
                 "own limits), printed as the model file's intercept_q_rad line")
      ->expected(3)
      ->delimiter(',');
  if (const auto status = common::parse_command_line(cli, argc, argv, "juggler posture")) {
    return *status;
  }
  cfg::Config config;
  if (const auto status = common::load_or_usage_error([&] {
        cfg::LoadOptions load;
        load.data_dir = data_dir;
        config = cfg::load_config(config_file, overrides, deployments, load);
      })) {
    return *status;
  }
  options.joint_margin_rad = margin_deg * 3.14159265358979323846 / 180.0;
  options.axis_m = config.law.center;
  options.apex_m = config.law.apex_height_m;
  options.capacity.torque_rows = !no_torque;
  options.capacity.gravity_mps2 = config.estimator.gravity_mps2;
  options.capacity.tilt_accel_max_rad_s2 = tilt_accel_max;
  const core::RobotModel& model = config.robot;
  const core::Kinematics kin(model);

  if (!intercept.empty()) {
    const std::optional<Arrival> a =
        earliest_posture(model, kin, model.q_home_rad, {intercept[0], intercept[1]}, intercept[2],
                         config.ik.position_margin_rad, kInterceptSeeds, 1);
    if (!a) {
      std::fprintf(stderr,
                   "juggler posture: no face-up posture inside the margins at (%g, %g, %g) m\n",
                   intercept[0], intercept[1], intercept[2]);
      return common::kExitFault;
    }
    std::printf(
        "reached from home in %.3f s at the latest joint's own limits; as the model "
        "file's line:\nintercept_q_rad: [",
        a->time_s);
    for (int i = 0; i < core::kJoints; ++i) std::printf("%s%.17g", i ? ", " : "", a->q_rad[i]);
    std::printf("]\n");
    return common::kExitOk;
  }
  const Candidate home = evaluate(model, kin, model.q_home_rad, options);
  std::printf("robot %s (%s), axis (%.3f, %.3f) m, apex %.3f m, %s\n", model.name.c_str(),
              config.robot_model_file.c_str(), options.axis_m.x(), options.axis_m.y(),
              options.apex_m, no_torque ? "joint acceleration box only" : "box and torque rows");
  std::printf("home pose now:%s\n%s",
              home.rejected.empty() ? "" : (" (" + home.rejected + ")").c_str(),
              format_table({home}, options.capacity.gravity_mps2).c_str());
  if (tilt_accel_max > 0.0) print_tilt_lever(model, kin, options.capacity);
  std::fprintf(stderr, "juggler posture: searching ...\n");
  const SearchResult result = search(model, options);
  std::printf("\n%zu seeds, %zu on the task, %zu admissible; the best:\n%s", result.seeds,
              result.on_task, result.admissible,
              format_table(result.best, options.capacity.gravity_mps2).c_str());
  if (result.best.empty()) {
    std::fprintf(stderr, "juggler posture: no admissible posture\n");
    return common::kExitFault;
  }
  const Candidate& best = result.best.front();
  std::printf("\nbest: a = %.2f m/s^2, %.2f x the home pose's %.2f\n", best.a_mps2,
              home.a_mps2 > 0.0 ? best.a_mps2 / home.a_mps2 : 0.0, home.a_mps2);
  if (!write) return common::kExitOk;
  std::ifstream in(config.robot_model_file);
  std::stringstream text;
  text << in.rdbuf();
  char comment[512];
  std::snprintf(
      comment, sizeof comment,
      "The home pose, written by `juggler posture --config %s --write`: paddle face up "
      "at\n(%.3f, %.3f, %.3f) m, vertical stroke capacity %.2f m/s^2 (%s), docs/posture.md.",
      config_file.c_str(), best.paddle_m.x(), best.paddle_m.y(), best.paddle_m.z(), best.a_mps2,
      best.centre.binding.c_str());
  const std::string updated = with_home_pose(text.str(), best.q_rad, comment);
  if (!common::write_file_or_report(config.robot_model_file, updated, "juggler posture")) {
    return common::kExitFault;
  }
  std::printf("wrote home_q_rad into %s\n", config.robot_model_file.c_str());
  return common::kExitOk;
}

}  // namespace juggler::posture
