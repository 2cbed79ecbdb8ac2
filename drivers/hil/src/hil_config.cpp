// The `hil:` / `lab:` section schema (README.md lists every key).
#include "juggler/hil/hil_config.hpp"

#include <net/if.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "juggler/can/can_config.hpp"
#include "juggler/fri/send_period.hpp"

namespace juggler::hil {
namespace {

namespace fs = std::filesystem;
using cfg::closed;
using cfg::kPositive;
using cfg::Map;
using cfg::Presence;
using cfg::up_to;

void read_port(Map& m, std::string_view key, std::uint16_t& out, int lo) {
  int port = out;
  m.optional(key, port, closed(lo, 65535));
  out = static_cast<std::uint16_t>(port);
}

void check_address(Map& m, std::string_view key, const std::string& address) {
  try {
    (void)fri::make_endpoint(address, 0);
  } catch (const std::exception&) {
    cfg::fail(m.where(key), m.path_of(key), "expected a dotted IPv4 address, got " + address);
  }
}

// `tracker_ids`: a list of 1 to 8 distinct ids (32 bits unsigned).
void read_tracker_ids(Map& m, dds::TrackerIds& out) {
  const cfg::Tree* value = m.take("tracker_ids", Presence::kOptional);
  if (value == nullptr) return;
  const std::string key = m.path_of("tracker_ids");
  if (value->kind != cfg::Tree::Kind::kList || value->items.empty() ||
      value->items.size() > dds::TrackerIds::kMax) {
    cfg::fail(value->origin, key,
              "expected a list of 1 to " + std::to_string(dds::TrackerIds::kMax) +
                  " tracker ids, got " + cfg::describe(*value));
  }
  dds::TrackerIds ids{};
  ids.count = 0;
  for (std::size_t i = 0; i < value->items.size(); ++i) {
    const std::string item_key = key + "[" + std::to_string(i) + "]";
    std::uint64_t id = 0;
    cfg::convert(value->items[i], item_key, id, closed(0, 4294967295.0));
    if (ids.contains(static_cast<std::uint32_t>(id))) {
      cfg::fail(value->items[i].origin, item_key,
                "expected each tracker id once, got " + std::to_string(id) + " again");
    }
    ids.ids[ids.count++] = static_cast<std::uint32_t>(id);
  }
  out = ids;
}

// The interface must be a name the XML can take, and the XML must have the one place it goes:
// otherwise Cyclone would bind whatever the file (or the environment) says.
void check_interface(Map& m, const dds::DdsParams& p) {
  if (!dds::valid_interface_name(p.network_interface)) {
    cfg::fail(m.where("interface"), m.path_of("interface"),
              "expected a network interface name (1-15 characters, no spaces, '/', quotes, '<', "
              "'>' or '&'), got '" +
                  p.network_interface + "'");
  }
  std::ifstream in(p.config_path);
  if (!in) return;  // the default XML, not found from here: configure() names it
  std::stringstream xml;
  xml << in.rdbuf();
  if (!dds::has_interface_placeholder(xml.str())) {
    const char* key = m.take("interface", Presence::kOptional) != nullptr ? "interface" : "config";
    cfg::fail(m.where(key), m.path_of(key),
              "expected a Cyclone XML with the placeholder " +
                  std::string(dds::kInterfacePlaceholder) + " where the interface " +
                  p.network_interface + " goes, got " + p.config_path + " without one");
  }
}

// 0 (off), or a rate from 0.1 Hz up to the control rate (a higher one would repeat no cycle, but
// says the config's author expected something the loop cannot give).
void check_state_rate(Map& m, double rate_hz, double send_period_s) {
  const double loop_hz = 1.0 / send_period_s;
  if (rate_hz == 0.0 || (rate_hz >= 0.1 && rate_hz <= loop_hz * (1.0 + 1e-9))) return;
  cfg::fail(m.where("state_rate_hz"), m.path_of("state_rate_hz"),
            "expected 0 (off) or a rate in [0.1, " + cfg::number_text(loop_hz) +
                "] Hz (at most the control rate, 1 / fri.send_period_s), got " +
                cfg::number_text(rate_hz));
}

std::shared_ptr<const cfg::BackendSettings> read_settings(Map& section, const cfg::Config& common) {
  auto settings = std::make_shared<HilSettings>();
  read_section(section, common, *settings);
  return settings;
}

}  // namespace

void read_dds_section(Map& m, const std::string& config_file, const std::string& data_dir,
                      dds::DdsParams& p, DdsSide side) {
  int domain = static_cast<int>(p.domain_id);
  m.optional("domain", domain, closed(0, 232));
  p.domain_id = static_cast<std::uint32_t>(domain);
  if (const cfg::Tree* xml = m.take("config", Presence::kOptional)) {
    std::string name;
    cfg::convert(*xml, m.path_of("config"), name);
    const fs::path dir =
        fs::path(xml->origin.file == cfg::kOverrideFile ? config_file : xml->origin.file)
            .parent_path();
    std::vector<fs::path> candidates{fs::path(name).is_absolute() ? fs::path(name) : dir / name};
    if (!data_dir.empty() && !fs::path(name).is_absolute())
      candidates.push_back(fs::path(data_dir) / name);
    bool found = false;
    for (const fs::path& c : candidates) {
      std::error_code ec;
      if (fs::is_regular_file(c, ec)) {
        p.config_path = c.lexically_normal().string();
        found = true;
        break;
      }
    }
    if (!found) {
      cfg::fail(xml->origin, m.path_of("config"),
                "expected a readable Cyclone XML file, got " + name + " (no file " +
                    candidates.front().lexically_normal().string() + ")");
    }
  }
  m.optional("interface", p.network_interface);
  check_interface(m, p);
  m.optional("ball_topic", p.ball_topic);
  m.optional("state_topic", p.state_topic);
  for (const auto& [key, topic] :
       {std::pair{"ball_topic", &p.ball_topic}, std::pair{"state_topic", &p.state_topic}}) {
    if (topic->empty())
      cfg::fail(m.where(key), m.path_of(key), "expected a topic name, got an empty string");
  }
  if (side == DdsSide::kReader) m.optional("state_rate_hz", p.state_rate_hz);
  int depth = static_cast<int>(p.reader_depth);
  m.optional("reader_depth", depth, closed(1, 10000));
  p.reader_depth = static_cast<std::uint32_t>(depth);
  if (side == DdsSide::kPublisher) {
    int tracker = static_cast<int>(p.tracker_id);
    m.optional("tracker_id", tracker, closed(0, 1 << 30));
    p.tracker_id = static_cast<std::uint32_t>(tracker);
  } else {
    read_tracker_ids(m, p.check.tracker_ids);
  }
  double max_age_s = hal::to_seconds(p.check.max_age_ns);
  m.optional("max_age_s", max_age_s, up_to(10.0));
  p.check.max_age_ns = hal::to_nanos(max_age_s);
  double future_s = hal::to_seconds(p.check.future_tolerance_ns);
  m.optional("future_tolerance_s", future_s, closed(0.0, 10.0));
  p.check.future_tolerance_ns = hal::to_nanos(future_s);
  m.optional("max_abs_position_m", p.check.max_abs_position_m, up_to(1000.0));
  m.optional("max_sigma_m", p.check.max_sigma_m, up_to(100.0));
  int jump = static_cast<int>(p.check.restart_min_jump);
  m.optional("restart_min_jump", jump, closed(1, 1 << 30));
  p.check.restart_min_jump = static_cast<std::uint32_t>(jump);
  double gap_s = hal::to_seconds(p.check.restart_gap_ns);
  m.optional("restart_gap_s", gap_s, up_to(1000.0));
  p.check.restart_gap_ns = hal::to_nanos(gap_s);
  m.choice(
      "tracker_clock", p.check.clock,
      {{"same_as_hal", dds::TrackerClock::kSameAsHal}, {"estimate", dds::TrackerClock::kEstimate}},
      Presence::kOptional);
  m.optional("max_drift_ppm", p.check.max_drift_ppm, closed(0.0, 1e5));
}

void read_fri_client_section(Map& m, fri::FriClientParams& p) {
  m.optional("local_address", p.local_address);
  check_address(m, "local_address", p.local_address);
  read_port(m, "local_port", p.local_port, 0);
  m.required("controller_address", p.controller_address);
  check_address(m, "controller_address", p.controller_address);
  // The controller's own port is required: only that endpoint is heard and answered.
  int controller_port = 0;
  m.required("controller_port", controller_port, closed(1, 65535));
  p.controller_port = static_cast<std::uint16_t>(controller_port);
  m.required("send_period_s", p.send_period_s, closed(0.001, 0.1));
  if (fri::send_period_ns(p.send_period_s) == 0) {
    cfg::fail(m.where("send_period_s"), m.path_of("send_period_s"),
              "expected a whole number of milliseconds (FRI send periods are 1-100 ms), got " +
                  cfg::number_text(p.send_period_s));
  }
  m.choice("framing", p.framing,
           {{"fri1", fri::Framing::kFri1Bare}, {"fri2", fri::Framing::kFri2LengthCrc}},
           Presence::kOptional);
  m.optional("startup_guard_s", p.startup_guard_s, closed(0.0, 10.0));
  m.optional("connect_timeout_s", p.connect_timeout_s, closed(0.0, 3600.0));
  m.optional("clamp_margin_rad", p.clamp_margin_rad, closed(0.0, 0.5));
  m.optional("command_expiry_s", p.command_expiry_s, up_to(1.0));
  if (const cfg::Tree* trip = m.take("tau_external_trip_Nm", Presence::kOptional)) {
    Eigen::Matrix<double, core::kJoints, 1> v;
    cfg::convert(*trip, m.path_of("tau_external_trip_Nm"), v, kPositive);
    for (int i = 0; i < core::kJoints; ++i)
      p.tau_external_trip_Nm[static_cast<std::size_t>(i)] = v[i];
  }
}

void read_section(Map& section, const cfg::Config& common, HilSettings& out) {
  section.section("fri", [&](Map& m) {
    read_fri_client_section(m, out.fri);
    // A command the core accepts must never be refused by the client's wire monitor.
    if (out.fri.clamp_margin_rad > common.ik.position_margin_rad) {
      cfg::fail(m.where("clamp_margin_rad"), m.path_of("clamp_margin_rad"),
                "expected at most ik.position_margin_rad (" +
                    cfg::number_text(common.ik.position_margin_rad) + "), got " +
                    cfg::number_text(out.fri.clamp_margin_rad));
    }
  });
  section.choice("ball_transport", out.ball_transport,
                 {{"dds", BallTransport::kDds}, {"can", BallTransport::kCan}}, Presence::kOptional);
  // Both sections are read (a config may carry both); only the chosen transport's is used. The
  // state is published over DDS with either transport, but beside a CAN ball only when
  // `dds.state_rate_hz` asks for it: a CAN set-up opens no DDS domain it was not told to.
  section.section("dds", [&](Map& m) {
    if (out.ball_transport == BallTransport::kCan) out.dds.state_rate_hz = 0.0;
    read_dds_section(m, common.file, common.data_dir, out.dds, DdsSide::kReader);
    check_state_rate(m, out.dds.state_rate_hz, out.fri.send_period_s);
  });
  section.section("can", [&](Map& m) { can::read_can_section(m, out.can); });
  out.fri.n_joints = core::kJoints;
  for (std::size_t i = 0; i < static_cast<std::size_t>(core::kJoints); ++i) {
    out.fri.q_min_rad[i] = common.robot.joints[i].q_min_rad;
    out.fri.q_max_rad[i] = common.robot.joints[i].q_max_rad;
    out.fri.qd_max_rad_s[i] = common.robot.joints[i].qd_max_rad_s;
    out.fri.qdd_max_rad_s2[i] = common.robot.joints[i].qdd_max_rad_s2;
  }
  out.fri.velocity_scale = common.ik.velocity_scale;
  out.fri.acceleration_scale = common.ik.acceleration_scale;
}

std::string missing_interface_warning(const std::string& key, const std::string& name) {
  if (::if_nametoindex(name.c_str()) != 0) return "";
  return key + ": network interface " + name +
         " does not exist on this machine (fine if the config is for another machine; a run here "
         "fails at configure)";
}

namespace {

cfg::DeploymentEntry section_entry(const char* name) {
  cfg::DeploymentEntry e{name, read_settings, nullptr, nullptr};
  const std::string section = name;
  e.machine_warnings = [section](const cfg::Config& config) {
    const auto& s = cfg::backend_settings<HilSettings>(config);
    const bool can = s.ball_transport == BallTransport::kCan;
    std::vector<std::string> warnings;
    const std::string w =
        can ? missing_interface_warning(section + ".can.interface", s.can.interface)
            : missing_interface_warning(section + ".dds.interface", s.dds.network_interface);
    if (!w.empty()) warnings.push_back(w);
    return warnings;
  };
  return e;
}

}  // namespace

cfg::DeploymentEntry hil_section_entry() { return section_entry(kHilName); }
cfg::DeploymentEntry lab_section_entry() { return section_entry(kLabName); }

}  // namespace juggler::hil
