#pragma once
// Settings of the DDS ball source and the state publisher (the YAML `dds:` section).
#include <cstdint>
#include <string>

#include "juggler/dds/sample_check.hpp"

namespace YAML {
class Node;
}

namespace juggler::dds {

struct DdsParams {
  std::uint32_t domain_id = 0;                 ///< DDS domain (0..232)
  /// Cyclone XML configuration file; empty: Cyclone's defaults (or CYCLONEDDS_URI if set).
  /// A relative path is taken relative to the process's working directory; the composition root
  /// resolves it against the data directory before handing it over.
  std::string config_path = "cfg/dds/loopback.xml";
  /// Network interface put into the XML in place of `${JUGGLER_DDS_INTERFACE:-lo}`; empty: leave
  /// the placeholder for Cyclone to expand from the environment (default `lo`).
  std::string network_interface = "lo";
  std::string ball_topic = "juggler/ball";
  std::string state_topic = "juggler/state";
  /// Reader history per tracker (keep-last depth): samples held between two polls.
  std::uint32_t reader_depth = 32;
  /// Tracker id this publisher writes as (DdsBallPublisher only).
  std::uint32_t tracker_id = 1;
  SampleCheckParams check;
};

/// Reads a `dds:` section (the node itself, not its parent) over the defaults in `base`. Keys:
/// domain, config, interface, ball_topic, state_topic, reader_depth, tracker_id, max_age_s,
/// future_tolerance_s, max_abs_position_m, max_sigma_m, restart_min_jump, restart_gap_s,
/// tracker_clock (same_as_hal | estimate), max_drift_ppm. Throws std::runtime_error naming the key
/// on an unknown key or a bad value. Start-up only.
[[nodiscard]] DdsParams read_dds_params(const YAML::Node& node, DdsParams base = {});

/// The XML text handed to Cyclone: the file at `params.config_path` with the interface put in.
/// Throws std::runtime_error if the file cannot be read. Start-up only.
[[nodiscard]] std::string load_cyclone_config(const DdsParams& params);

}  // namespace juggler::dds
