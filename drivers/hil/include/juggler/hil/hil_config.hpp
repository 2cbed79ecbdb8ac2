#pragma once
// The `hil` and `lab` deployments' config section: the FRI client and the ball source, over DDS
// or CAN (`ball_transport`).
//   hil:                      (or lab:)
//     ball_transport: dds | can   (default dds)
//     fri: {local_address, local_port, controller_address, controller_port, send_period_s,
//           framing, startup_guard_s, connect_timeout_s, clamp_margin_rad, command_expiry_s,
//           tau_external_trip_Nm}
//     dds: {domain, config, interface, ball_topic, state_topic, state_rate_hz, reader_depth,
//           tracker_ids, max_age_s, future_tolerance_s, max_abs_position_m, max_sigma_m,
//           restart_min_jump, restart_gap_s, tracker_clock, max_drift_ppm}
//                              (the ball with ball_transport: dds; the state with either transport:
//                               state_rate_hz defaults to 50 with dds, to 0 (off) with can)
//     can: {interface, id_base, trackers, max_age_s, pair_window_s, max_abs_position_m,
//     max_sigma_m,
//           min_quality_pct, max_counter_jump, silent_timeout_s, kernel_filter, error_frames}
//                                                               (ball_transport: can; docs/can.md)
// The joint limits of the client's clamp come from the robot model. Start-up only; throws
// cfg::ConfigError.
#include <cstdint>
#include <string>
#include <string_view>

#include "juggler/can/params.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/cfg/tree.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/fri/fri_client.hpp"

namespace juggler::hil {

inline constexpr const char* kHilName = "hil";
inline constexpr const char* kLabName = "lab";

/// How the ball reaches the juggler.
enum class BallTransport : std::uint8_t { kDds, kCan };

/// The validated `hil:` (or `lab:`) section.
struct HilSettings final : cfg::BackendSettings {
  fri::FriClientParams fri;
  BallTransport ball_transport = BallTransport::kDds;
  dds::DdsParams dds;  ///< used with kDds
  can::CanParams can;  ///< used with kCan
};

/// Which end of the ball topic a `dds:` section configures: the juggler reads it and accepts
/// the trackers in `tracker_ids`; a publisher (the emulator) writes as `tracker_id`. Each side
/// takes only its own key of the two.
enum class DdsSide : std::uint8_t { kReader, kPublisher };

/// Reads the keys of a `dds:` map into `out`. `config` (the Cyclone XML) is resolved relative to
/// the file that wrote it, then to `data_dir`; it must exist and, when it can be read here, hold
/// the interface placeholder (dds::kInterfacePlaceholder) outside comments; `interface` must be
/// a valid interface name (whether it exists on this machine is configure()'s check, since a
/// config is often checked elsewhere; `--check-config` only warns: missing_interface_warning). The
/// default side is the emulator's.
void read_dds_section(cfg::Map& m, const std::string& config_file, const std::string& data_dir,
                      dds::DdsParams& out, DdsSide side = DdsSide::kPublisher);

/// Reads the keys of the client's `fri:` map into `out`.
void read_fri_client_section(cfg::Map& m, fri::FriClientParams& out);

/// Reads a whole `hil:` / `lab:` section; joint limits from `common.robot`.
void read_section(cfg::Map& section, const cfg::Config& common, HilSettings& out);

/// "KEY: network interface NAME does not exist on this machine ..." when `if_nametoindex` does
/// not know `name`; empty when it exists. For `--check-config`'s warnings (configure fails on it).
[[nodiscard]] std::string missing_interface_warning(const std::string& key,
                                                    const std::string& name);

/// The registry's entries with their readers and machine warnings (no factory): config checks.
[[nodiscard]] cfg::DeploymentEntry hil_section_entry();
[[nodiscard]] cfg::DeploymentEntry lab_section_entry();

}  // namespace juggler::hil
