#pragma once
// The validated configuration of one `juggler-emulator` run (cfg/emulator.yaml; every key in
// README.md). Start-up only: loading allocates and throws cfg::ConfigError.
#include <cstdint>
#include <string>
#include <vector>

#include "emulator/ball_faults.hpp"
#include "emulator/fri_tap.hpp"
#include "emulator/link_faults.hpp"
#include "emulator/quality_fault.hpp"
#include "juggler/can/params.hpp"
#include "juggler/cfg/config.hpp"
#include "juggler/core/robot_model.hpp"
#include "juggler/dds/params.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/hil/hil_config.hpp"
#include "juggler/sim/sim_config.hpp"

namespace juggler::emu {

struct EmulatorConfig {
  std::string file;
  std::uint64_t seed = 1;   ///< `seed`: camera noise and dropouts, fault draws
  std::string robot_model;  ///< `robot.model` as written
  std::string robot_model_file;
  core::RobotModel robot;
  double duration_s = 0.0;  ///< `run.duration_s`; 0: until SIGINT or SIGTERM
  /// `run.poll_interval_s`: between send periods the loop looks for answers this often, so the
  /// answer latency the quality model sees is measured to about this (plus the wake-up latency).
  double poll_interval_s = 0.0001;
  /// `run.ball_release_after_s`: one ball per session: at each entry into COMMANDING_ACTIVE the
  /// ball is taken out of play (not seen by the tracker) and put back at its start this long
  /// after; < 0 releases it at once, and only at the start of the run.
  double ball_release_after_s = 1.0;
  /// `run.ball_release_home_tolerance_rad`: and only once the arm stands at its home pose (every
  /// joint within this of the model's home, at rest), as a person throws the ball to an arm that
  /// is ready; < 0: on the timer alone. A second run starts where the first left the arm.
  double ball_release_home_tolerance_rad = 0.02;
  /// `run.reserve_ball_after_s`: once released, a ball that has been below `reserve_below_m`
  /// (robot base frame) this long is put back at its start, as a person would throw it in again.
  /// 0: never.
  double reserve_ball_after_s = 0.0;
  /// `run.keep_cpus_awake`: while the loop runs, one SCHED_IDLE thread per CPU spins, so no CPU
  /// ever halts. On a VM without a cpuidle driver a halted vCPU wakes hundreds of microseconds
  /// late (the answer latency's p99 was 600 us at 1 ms without, 80 us with, measured); a real
  /// robot controller never idles like that. Costs every idle cycle of the machine, and on the
  /// machines of 2026-12 it stalled both processes 50-100 ms at a time (docs/protocol.md): off by
  /// default.
  bool keep_cpus_awake = false;
  double reserve_below_m = 0.3;
  /// `run.start_q_rad`: the plant's joint positions at the start, at rest (rad; default the
  /// robot model's home), inside the joint limits.
  core::Vec7 start_q_rad = core::Vec7::Zero();
  sim::SimSettings world;    ///< `sim:` as in cfg/sim.yaml; `period_s` is the FRI send period
  fri::FriServerParams fri;  ///< `fri:`; the joint limits come from the robot model
  bool dds_enabled = true;   ///< `dds.enabled`
  dds::DdsParams dds;        ///< `dds:` (the publisher's side)
  /// `ball_transport`: the tracker publishes over DDS (`dds:`, default) or CAN (`can:`).
  hil::BallTransport ball_transport = hil::BallTransport::kDds;
  can::CanPublisherParams can;    ///< `can:` (interface, id_base, tracker_id)
  LinkFaultParams fri_to_client;  ///< `faults.fri.to_client`
  JunkParams fri_junk;            ///< `faults.fri.to_client.junk_probability`
  LinkFaultParams fri_to_robot;   ///< `faults.fri.to_robot` (loss, bursts, outage, corruption)
  /// `faults.fri.fair_at_s`, `faults.fri.fair_s`: the quality reads FAIR (at most) for a window;
  /// `faults.fri.command_at_fair` (in `fri`, FriServerParams::command_at_fair) keeps commanding.
  QualityFaultParams fri_quality;
  BallFaultParams ball_faults;     ///< `faults.ball`
  cfg::RealtimeSettings realtime;  ///< `realtime:`, the keys of the juggler's (README)
};

/// Loads `path` (with `base:`), applies `key.path=value` overrides, validates everything and
/// resolves the robot model (a bare name next to the file, one folder up, then in `data_dir`'s
/// robots/) and the DDS XML (relative to the file that names it, then `data_dir`). Throws
/// cfg::ConfigError `FILE:LINE: KEY: expected ..., got ...`.
[[nodiscard]] EmulatorConfig load_emulator_config(const std::string& path,
                                                  const std::vector<std::string>& overrides,
                                                  const std::string& data_dir);

}  // namespace juggler::emu
