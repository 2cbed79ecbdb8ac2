// The emulator's config schema (README.md lists every key).
#include "emulator/emulator_config.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "juggler/can/can_config.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/cfg/tree.hpp"
#include "juggler/fri/send_period.hpp"
#include "juggler/hil/hil_config.hpp"
#include "juggler/sim/deployment.hpp"

namespace juggler::emu {
namespace {

namespace fs = std::filesystem;
using cfg::closed;
using cfg::kNonNegative;
using cfg::kPositive;
using cfg::kProbability;
using cfg::Map;
using cfg::Presence;
using cfg::Tree;
using cfg::up_to;

constexpr cfg::Range kUnit = closed(0.0, 1.0);

std::string dir_of(const Tree& value, const std::string& config_file) {
  return fs::path(value.origin.file == cfg::kOverrideFile ? config_file : value.origin.file)
      .parent_path()
      .string();
}

void read_robot(const Tree& value, const std::string& config_file, const std::string& data_dir,
                EmulatorConfig& c) {
  cfg::convert(value, "robot.model", c.robot_model);
  const std::string& name = c.robot_model;
  const fs::path dir = dir_of(value, config_file);
  const bool is_path = name.find('/') != std::string::npos || name.ends_with(".yaml");
  std::vector<fs::path> candidates;
  if (is_path) {
    candidates = {dir / name};
  } else {
    candidates = {dir / "robots" / (name + ".yaml"), dir / ".." / "robots" / (name + ".yaml")};
    if (!data_dir.empty()) candidates.push_back(fs::path(data_dir) / "robots" / (name + ".yaml"));
  }
  for (const fs::path& p : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      c.robot_model_file = p.lexically_normal().string();
      c.robot = cfg::load_robot_model(c.robot_model_file);
      return;
    }
  }
  cfg::fail(value.origin, "robot.model",
            "expected a shipped robot name or a model file path, got " + cfg::describe(value) +
                " (no file " + candidates.front().lexically_normal().string() + ")");
}

void read_link(Map& m, LinkFaultParams& p) {
  m.optional("drop_probability", p.drop_probability, kUnit);
  m.optional("burst_probability", p.burst_probability, kUnit);
  m.optional("burst_length", p.burst_length, closed(1.0, 1e6));
  m.optional("delay_s", p.delay_s, closed(0.0, 10.0));
  m.optional("jitter_s", p.jitter_s, closed(0.0, 10.0));
  m.optional("duplicate_probability", p.duplicate_probability, kUnit);
  m.optional("reorder_probability", p.reorder_probability, kUnit);
  m.optional("reorder_hold_s", p.reorder_hold_s, closed(0.0, 10.0));
  m.optional("corrupt_probability", p.corrupt_probability, kUnit);
  m.optional("corrupt_bytes", p.corrupt_bytes, closed(1, 1500));
  m.optional("outage_at_s", p.outage_at_s, closed(-1.0, 1e6));
  m.optional("outage_s", p.outage_s, closed(0.0, 1e6));
}

void read_ball_faults(Map& m, BallFaultParams& p) {
  m.optional("outage_at_s", p.outage_at_s, closed(-1.0, 1e6));
  m.optional("outage_s", p.outage_s, closed(0.0, 1e6));
  m.optional("stuck_at_s", p.stuck_at_s, closed(-1.0, 1e6));
  m.optional("stuck_s", p.stuck_s, closed(0.0, 1e6));
  m.optional("outlier_probability", p.outlier_probability, kUnit);
  m.optional("outlier_m", p.outlier_m, closed(0.0, 100.0));
  m.optional("backwards_at_s", p.backwards_at_s, closed(-1.0, 1e6));
  m.optional("backwards_s", p.backwards_s, closed(0.0, 100.0));
  m.optional("restart_at_s", p.restart_at_s, closed(-1.0, 1e6));
}

void read_port(Map& m, std::string_view key, std::uint16_t& out, Presence presence) {
  int port = out;
  if (presence == Presence::kRequired) {
    m.required(key, port, closed(1, 65535));
  } else {
    m.optional(key, port, closed(1, 65535));
  }
  out = static_cast<std::uint16_t>(port);
}

void read_quality(Map& m, fri::QualityThresholds& q) {
  m.optional("window", q.window, closed(10, 1000));
  m.optional("min_samples", q.min_samples, closed(1, 1000));
  m.optional("excellent_miss", q.excellent_miss, kUnit);
  m.optional("excellent_latency", q.excellent_latency, kPositive);
  m.optional("excellent_jitter", q.excellent_jitter, kPositive);
  m.optional("good_miss", q.good_miss, kUnit);
  m.optional("good_latency", q.good_latency, kPositive);
  m.optional("good_jitter", q.good_jitter, kPositive);
  m.optional("fair_miss", q.fair_miss, kUnit);
  m.optional("poor_after_silence_s", q.poor_after_silence_s, closed(0.001, 10.0));
  if (q.min_samples > q.window) {
    cfg::fail(m.where("min_samples"), m.path_of("min_samples"),
              "expected at most fri.quality.window (" + std::to_string(q.window) + "), got " +
                  std::to_string(q.min_samples));
  }
}

void read_fri(Map& m, fri::FriServerParams& p) {
  m.optional("address", p.local_address);
  read_port(m, "port", p.local_port, Presence::kOptional);
  m.optional("client_address", p.client_address);
  read_port(m, "client_port", p.client_port, Presence::kOptional);
  for (const auto& [key, addr] :
       {std::pair{"address", &p.local_address}, std::pair{"client_address", &p.client_address}}) {
    try {
      (void)fri::make_endpoint(*addr, 0);
    } catch (const std::exception&) {
      cfg::fail(m.where(key), m.path_of(key), "expected a dotted IPv4 address, got " + *addr);
    }
  }
  m.choice("framing", p.framing,
           {{"fri1", fri::Framing::kFri1Bare}, {"fri2", fri::Framing::kFri2LengthCrc}},
           Presence::kOptional);
  m.optional("auto_start_commanding", p.auto_start_commanding);
  m.optional("commanding_wait_periods", p.commanding_wait_periods, closed(1, 100000));
  m.optional("wait_tolerance_rad", p.wait_tolerance_rad, closed(0.0, 0.1));
  m.optional("answer_timeout_s", p.answer_timeout_s, closed(0.001, 10.0));
  m.optional("delta_slack", p.delta_slack, closed(1.0, 10.0));
  m.choice("operation_mode", p.operation_mode,
           {{"T1", fri::OperationMode::kT1},
            {"T2", fri::OperationMode::kT2},
            {"AUT", fri::OperationMode::kAutomatic}},
           Presence::kOptional);
  m.section("quality", [&](Map& q) { read_quality(q, p.quality); });
}

// `run.start_q_rad`: 7 positions, each inside its joint's limits.
void read_start_q(Map& m, const core::RobotModel& robot, core::Vec7& q) {
  q = robot.q_home_rad;
  const Tree* value = m.take("start_q_rad", Presence::kOptional);
  if (value == nullptr) return;
  const std::string key = m.path_of("start_q_rad");
  cfg::convert(*value, key, q, cfg::kAnyValue);
  for (std::size_t i = 0; i < static_cast<std::size_t>(core::kJoints); ++i) {
    const core::Joint& j = robot.joints[i];
    const auto k = static_cast<int>(i);
    if (q[k] < j.q_min_rad || q[k] > j.q_max_rad) {
      cfg::fail(value->items[i].origin, key + "[" + std::to_string(i) + "]",
                "expected a position inside A" + std::to_string(i + 1) + "'s limits [" +
                    cfg::number_text(j.q_min_rad) + ", " + cfg::number_text(j.q_max_rad) +
                    "] rad, got " + cfg::number_text(q[k]));
    }
  }
}

}  // namespace

EmulatorConfig load_emulator_config(const std::string& path,
                                    const std::vector<std::string>& overrides,
                                    const std::string& data_dir) {
  Tree root = cfg::load_with_base(path);
  for (const std::string& assignment : overrides) cfg::apply_override(root, assignment);

  EmulatorConfig c;
  c.file = path;
  Map top(root, "");
  top.required("seed", c.seed, kNonNegative);
  top.section("robot", [&](Map& m) {
    if (const Tree* model = m.take("model", Presence::kRequired))
      read_robot(*model, path, data_dir, c);
  });
  top.section("run", [&](Map& m) {
    m.optional("duration_s", c.duration_s, kNonNegative);
    m.optional("poll_interval_s", c.poll_interval_s, closed(1e-5, 0.01));
    m.optional("ball_release_after_s", c.ball_release_after_s, closed(-1.0, 1e6));
    m.optional("ball_release_home_tolerance_rad", c.ball_release_home_tolerance_rad,
               closed(-1.0, 3.2));
    m.optional("reserve_ball_after_s", c.reserve_ball_after_s, closed(0.0, 1e6));
    m.optional("keep_cpus_awake", c.keep_cpus_awake);
    m.optional("reserve_below_m", c.reserve_below_m, closed(-100.0, 100.0));
    read_start_q(m, c.robot, c.start_q_rad);
  });
  top.section("realtime", [&](Map& m) { cfg::read_realtime(m, c.realtime); });
  top.section("sim", [&](Map& m) {
    sim::read_section(m, c.world);
    sim::check_engine_model(m, c.robot, c.world);
    const hal::Nanos T = fri::send_period_ns(c.world.period_s);
    constexpr hal::Nanos kMs = fri::kNanosPerMilli;
    if (!(T == 1 * kMs || T == 2 * kMs || T == 5 * kMs || T == 10 * kMs)) {
      cfg::fail(m.where("period_s"), "sim.period_s",
                "expected an FRI send period of 0.001, 0.002, 0.005 or 0.01 s, got " +
                    cfg::number_text(c.world.period_s));
    }
    c.fri.send_period_s = c.world.period_s;
  });
  c.world.scenario.seed = c.seed;
  top.section("fri", [&](Map& m) { read_fri(m, c.fri); });
  top.choice("ball_transport", c.ball_transport,
             {{"dds", hil::BallTransport::kDds}, {"can", hil::BallTransport::kCan}},
             Presence::kOptional);
  top.section("dds", [&](Map& m) {
    m.optional("enabled", c.dds_enabled);
    hil::read_dds_section(m, path, data_dir, c.dds);
  });
  top.section("can", [&](Map& m) { can::read_can_publisher_section(m, c.can); });
  top.section("faults", [&](Map& m) {
    m.section("fri", [&](Map& f) {
      f.optional("command_at_fair", c.fri.command_at_fair);
      f.optional("fair_at_s", c.fri_quality.fair_at_s, closed(-1.0, 1e6));
      f.optional("fair_s", c.fri_quality.fair_s, closed(0.0, 1e6));
      f.section("to_client", [&](Map& d) {
        read_link(d, c.fri_to_client);
        d.optional("junk_probability", c.fri_junk.probability, kUnit);
      });
      f.section("to_robot", [&](Map& d) {
        read_link(d, c.fri_to_robot);
        if (!LinkImpairment::supports_in_place(c.fri_to_robot)) {
          cfg::fail(f.where("to_robot"), "faults.fri.to_robot",
                    "expected only loss, bursts, outage and corruption (delay, jitter, duplicates "
                    "and reordering: faults.fri.to_client), got one of those");
        }
      });
    });
    m.section("ball", [&](Map& b) { read_ball_faults(b, c.ball_faults); });
  });
  top.done();

  // The joint limits the "illegal axis delta" check holds commands to.
  c.fri.n_joints = core::kJoints;
  for (std::size_t i = 0; i < static_cast<std::size_t>(core::kJoints); ++i) {
    const core::Joint& j = c.robot.joints[i];
    c.fri.q_min_rad[i] = j.q_min_rad;
    c.fri.q_max_rad[i] = j.q_max_rad;
    c.fri.qd_max_rad_s[i] = j.qd_max_rad_s;
    c.fri.qdd_max_rad_s2[i] = j.qdd_max_rad_s2;
  }
  return c;
}

}  // namespace juggler::emu
