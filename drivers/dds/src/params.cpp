#include "juggler/dds/params.hpp"

#include <yaml-cpp/yaml.h>

#include <net/if.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace juggler::dds {
namespace {

[[noreturn]] void bad(const std::string& key, const std::string& why) {
  throw std::runtime_error("dds." + key + ": " + why);
}

template <typename T>
T get(const YAML::Node& node, const std::string& key) {
  try {
    return node[key].as<T>();
  } catch (const YAML::Exception&) {
    bad(key, "not a valid value");
  }
}

Nanos seconds_to_ns(const YAML::Node& node, const std::string& key) {
  const double s = get<double>(node, key);
  if (!std::isfinite(s) || s <= 0.0 || s > 1e6) bad(key, "must be a positive number of seconds");
  return hal::to_nanos(s);
}

}  // namespace

DdsParams read_dds_params(const YAML::Node& node, DdsParams p) {
  if (!node || node.IsNull()) return p;
  if (!node.IsMap()) throw std::runtime_error("dds: must be a mapping");
  static const std::set<std::string> kKeys = {
      "domain",       "config",           "interface",          "ball_topic",
      "state_topic",  "state_rate_hz",    "reader_depth",       "tracker_id",
      "tracker_ids",  "max_age_s",        "future_tolerance_s", "max_abs_position_m",
      "max_sigma_m",  "restart_min_jump", "restart_gap_s",      "tracker_clock",
      "max_drift_ppm"};
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (kKeys.count(key) == 0) bad(key, "unknown key");
  }
  if (node["domain"]) {
    const auto d = get<long long>(node, "domain");
    if (d < 0 || d > 232) bad("domain", "must be 0..232");
    p.domain_id = static_cast<std::uint32_t>(d);
  }
  if (node["config"]) p.config_path = get<std::string>(node, "config");
  if (node["interface"]) {
    p.network_interface = get<std::string>(node, "interface");
    if (!valid_interface_name(p.network_interface))
      bad("interface", "not a network interface name");
  }
  if (node["ball_topic"]) p.ball_topic = get<std::string>(node, "ball_topic");
  if (node["state_topic"]) p.state_topic = get<std::string>(node, "state_topic");
  if (p.ball_topic.empty()) bad("ball_topic", "must not be empty");
  if (p.state_topic.empty()) bad("state_topic", "must not be empty");
  if (node["state_rate_hz"]) {
    p.state_rate_hz = get<double>(node, "state_rate_hz");
    if (!std::isfinite(p.state_rate_hz) || p.state_rate_hz < 0.0) {
      bad("state_rate_hz", "must be 0 (off) or a positive rate in Hz");
    }
  }
  if (node["reader_depth"]) {
    const auto d = get<long long>(node, "reader_depth");
    if (d < 1 || d > 10000) bad("reader_depth", "must be 1..10000");
    p.reader_depth = static_cast<std::uint32_t>(d);
  }
  if (node["tracker_id"]) {
    const auto d = get<long long>(node, "tracker_id");
    if (d < 0 || d > 0xffffffffLL) bad("tracker_id", "must fit 32 bits unsigned");
    p.tracker_id = static_cast<std::uint32_t>(d);
  }
  SampleCheckParams& c = p.check;
  if (node["tracker_ids"]) {
    const YAML::Node ids = node["tracker_ids"];
    if (!ids.IsSequence() || ids.size() < 1 || ids.size() > TrackerIds::kMax) {
      bad("tracker_ids", "must be a list of 1 to 8 tracker ids");
    }
    TrackerIds t{};
    t.count = 0;
    for (const YAML::Node& id : ids) {
      long long v = -1;
      try {
        v = id.as<long long>();
      } catch (const YAML::Exception&) {
        bad("tracker_ids", "not a valid value");
      }
      if (v < 0 || v > 0xffffffffLL) bad("tracker_ids", "each must fit 32 bits unsigned");
      if (t.contains(static_cast<std::uint32_t>(v))) bad("tracker_ids", "an id is listed twice");
      t.ids[t.count++] = static_cast<std::uint32_t>(v);
    }
    c.tracker_ids = t;
  }
  if (node["max_age_s"]) c.max_age_ns = seconds_to_ns(node, "max_age_s");
  if (node["future_tolerance_s"]) c.future_tolerance_ns = seconds_to_ns(node, "future_tolerance_s");
  if (node["restart_gap_s"]) c.restart_gap_ns = seconds_to_ns(node, "restart_gap_s");
  if (node["max_abs_position_m"]) {
    c.max_abs_position_m = get<double>(node, "max_abs_position_m");
    if (!(c.max_abs_position_m > 0.0) || !std::isfinite(c.max_abs_position_m))
      bad("max_abs_position_m", "must be positive");
  }
  if (node["max_sigma_m"]) {
    c.max_sigma_m = get<double>(node, "max_sigma_m");
    if (!(c.max_sigma_m > 0.0) || !std::isfinite(c.max_sigma_m))
      bad("max_sigma_m", "must be positive");
  }
  if (node["restart_min_jump"]) {
    const auto d = get<long long>(node, "restart_min_jump");
    if (d < 1 || d > 0x7fffffffLL) bad("restart_min_jump", "must be at least 1");
    c.restart_min_jump = static_cast<std::uint32_t>(d);
  }
  if (node["tracker_clock"]) {
    const auto v = get<std::string>(node, "tracker_clock");
    if (v == "same_as_hal")
      c.clock = TrackerClock::kSameAsHal;
    else if (v == "estimate")
      c.clock = TrackerClock::kEstimate;
    else
      bad("tracker_clock", "must be same_as_hal or estimate");
  }
  if (node["max_drift_ppm"]) {
    c.max_drift_ppm = get<double>(node, "max_drift_ppm");
    if (!(c.max_drift_ppm >= 0.0) || c.max_drift_ppm > 1e5) bad("max_drift_ppm", "must be 0..1e5");
  }
  return p;
}

bool valid_interface_name(std::string_view name) noexcept {
  if (name.empty() || name.size() >= IFNAMSIZ) return false;
  for (const char c : name) {
    if (static_cast<unsigned char>(c) <= ' ' || c == '/' || c == '"' || c == '\'' || c == '<' ||
        c == '>' || c == '&' || c == 0x7f) {
      return false;
    }
  }
  return true;
}

bool has_interface_placeholder(std::string_view xml) {
  std::string_view::size_type at = 0;
  for (;;) {
    const auto comment = xml.find("<!--", at);
    const auto hit = xml.find(kInterfacePlaceholder, at);
    if (hit == std::string_view::npos) return false;
    if (comment == std::string_view::npos || hit < comment) return true;
    const auto end = xml.find("-->", comment + 4);
    if (end == std::string_view::npos) return false;  // the rest is one unterminated comment
    at = end + 3;
  }
}

std::string load_cyclone_config(const DdsParams& params) {
  if (params.config_path.empty()) {
    throw std::runtime_error("dds.config: no Cyclone XML given to put the interface " +
                             params.network_interface + " in");
  }
  if (!valid_interface_name(params.network_interface)) {
    throw std::runtime_error("dds.interface: '" + params.network_interface +
                             "' is not a network interface name");
  }
  std::ifstream in(params.config_path);
  if (!in) throw std::runtime_error("dds: cannot read Cyclone config " + params.config_path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  if (!has_interface_placeholder(xml)) {
    throw std::runtime_error("dds.config: " + params.config_path + " has no " +
                             std::string(kInterfacePlaceholder) + " to put the interface " +
                             params.network_interface + " in");
  }
  for (auto pos = xml.find(kInterfacePlaceholder); pos != std::string::npos;
       pos = xml.find(kInterfacePlaceholder, pos + params.network_interface.size())) {
    xml.replace(pos, kInterfacePlaceholder.size(), params.network_interface);
  }
  return xml;
}

void check_interface_exists(const std::string& name) {
  if (if_nametoindex(name.c_str()) == 0) {
    const int err = errno;
    throw std::runtime_error("dds.interface: no network interface " + name + " on this machine (" +
                             std::strerror(err) + ")");
  }
}

}  // namespace juggler::dds
