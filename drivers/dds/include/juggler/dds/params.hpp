#pragma once
// Settings of the DDS ball source and the state publisher (the YAML `dds:` section), and the
// Cyclone XML they open their domain with.
#include <cstdint>
#include <string>
#include <string_view>

#include "juggler/dds/sample_check.hpp"

namespace YAML {
class Node;
}

namespace juggler::dds {

/// The one spelling of the interface placeholder in every Cyclone XML the juggler opens: it is
/// always replaced by `DdsParams::network_interface` (`dds.interface`), and an XML without it
/// (outside comments) is refused. Cyclone's own tools, reading the file through CYCLONEDDS_URI,
/// expand it from the environment variable of that name.
inline constexpr std::string_view kInterfacePlaceholder = "${JUGGLER_DDS_INTERFACE}";

struct DdsParams {
  std::uint32_t domain_id = 0;  ///< DDS domain (0..232)
  /// Cyclone XML configuration file (required: it is where the interface goes). A relative path
  /// is taken relative to the process's working directory; the composition root resolves it
  /// against the data directory before handing it over.
  std::string config_path = "cfg/dds/loopback.xml";
  /// Network interface (a name, as `ip link` shows it) put into the XML in place of
  /// kInterfacePlaceholder; Cyclone binds it, and only it, or the domain is not opened.
  std::string network_interface = "lo";
  std::string ball_topic = "juggler/ball";
  std::string state_topic = "juggler/state";
  /// Rate at which the juggler publishes its state on `state_topic` (Hz), decimating the
  /// cycles; 0 (the default): not published (DdsStatePublisher). Opt-in: with it on, the hil
  /// label lost a session to a 50 ms stall of the loop more often (docs/notes.md).
  double state_rate_hz = 0.0;
  /// Reader history per tracker (keep-last depth): samples held between two polls.
  std::uint32_t reader_depth = 32;
  /// Tracker id this publisher writes as (DdsBallPublisher only).
  std::uint32_t tracker_id = 1;
  SampleCheckParams check;
};

/// Reads a `dds:` section (the node itself, not its parent) over the defaults in `base`. Keys:
/// domain, config, interface, ball_topic, state_topic, state_rate_hz, reader_depth, tracker_id,
/// tracker_ids, max_age_s, future_tolerance_s, max_abs_position_m, max_sigma_m, restart_min_jump,
/// restart_gap_s, tracker_clock (same_as_hal | estimate), max_drift_ppm. Throws
/// std::runtime_error naming the key on an unknown key or a bad value. Start-up only.
[[nodiscard]] DdsParams read_dds_params(const YAML::Node& node, DdsParams base = {});

/// True for a name Linux could give an interface and that can go into an XML attribute as it
/// is: 1-15 characters, none of them whitespace, '/', quotes, '<', '>' or '&'.
[[nodiscard]] bool valid_interface_name(std::string_view name) noexcept;

/// True if `xml` holds kInterfacePlaceholder outside its comments.
[[nodiscard]] bool has_interface_placeholder(std::string_view xml);

/// The XML text handed to Cyclone: the file at `params.config_path` with every
/// kInterfacePlaceholder replaced by `params.network_interface`. Throws std::runtime_error, one
/// line naming the file, if there is no file, it cannot be read, the interface name is not valid
/// or the XML has no placeholder. Does not look at the machine's interfaces. Start-up only.
[[nodiscard]] std::string load_cyclone_config(const DdsParams& params);

/// Throws std::runtime_error (`dds.interface: no network interface NAME on this machine`) unless
/// an interface of that name exists here (if_nametoindex). Start-up only.
void check_interface_exists(const std::string& name);

}  // namespace juggler::dds
