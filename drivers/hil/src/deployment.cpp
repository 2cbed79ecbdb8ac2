#include "juggler/hil/deployment.hpp"


namespace juggler::hil {
namespace {

std::unique_ptr<hal::Deployment> make(const std::string& name, const cfg::Config& config) {
  return std::make_unique<HilDeployment>(name, cfg::backend_settings<HilSettings>(config));
}


// The CAN source's figures (docs/can.md, "Counters"): every verdict, every fault, the rest.
void can_statistics(const can::CanBallSource& b, std::vector<std::pair<std::string, double>>& s) {
  const can::AssemblerCounters& c = b.counters();
  const can::SourceCounters& k = b.source_counters();
  for (std::size_t v = 0; v < can::kVerdictCount; ++v) {
    s.emplace_back(std::string("can_ball_") + can::to_string(static_cast<can::Verdict>(v)),
                   static_cast<double>(c.by_verdict[v]));
  }
  s.emplace_back("ball_samples_accepted", static_cast<double>(c.count(can::Verdict::kAccepted)));
  s.emplace_back("can_ball_frames", static_cast<double>(c.frames));
  s.emplace_back("can_ball_lost_samples", static_cast<double>(c.lost_samples));
  s.emplace_back("can_ball_resyncs", static_cast<double>(c.resyncs));
  s.emplace_back("can_ball_silent_timeouts", static_cast<double>(c.silent_timeouts));
  for (std::size_t f = 0; f < can::kCanFaultCount; ++f) {
    s.emplace_back(std::string("can_fault_") + can::to_string(static_cast<can::CanFault>(f)),
                   static_cast<double>(k.faults[f]));
  }
  s.emplace_back("can_error_frames", static_cast<double>(k.error_frames));
  s.emplace_back("can_kernel_dropped", static_cast<double>(k.kernel_dropped));
  s.emplace_back("can_read_errors", static_cast<double>(k.read_errors));
  s.emplace_back("can_ball_age_at_send_median_us", hal::to_micros(c.age.median_ns()));
  s.emplace_back("can_ball_age_at_send_max_us", hal::to_micros(c.age.max_ns()));
  // Capture to the loop's poll, on the HAL clock: the camera's latency, the bus, the socket.
  s.emplace_back("ball_sample_age_median_us", hal::to_micros(k.age_at_poll.median_ns()));
  s.emplace_back("ball_sample_age_p99_us", hal::to_micros(k.age_at_poll.p99_ns()));
  s.emplace_back("ball_sample_age_max_us", hal::to_micros(k.age_at_poll.max_ns()));
}

}  // namespace

HilDeployment::HilDeployment(std::string name, const HilSettings& settings)
    : name_(std::move(name)),
      arm_(settings.fri, clock_) {
  if (settings.ball_transport == BallTransport::kCan) {
    can_ball_ = std::make_unique<can::CanBallSource>(settings.can, clock_);
    ball_ = can_ball_.get();
    ball_description_ = "CAN on " + settings.can.interface;
  } else {
    dds_ball_ = std::make_unique<dds::DdsBallSource>(settings.dds, clock_);
    ball_ = dds_ball_.get();
    ball_description_ = "DDS topic " + settings.dds.ball_topic + ", domain " +
                        std::to_string(settings.dds.domain_id) + ", interface " +
                        settings.dds.network_interface;
  }
  if (settings.dds.state_rate_hz > 0.0) {
    state_ = std::make_unique<dds::DdsStatePublisher>(settings.dds);
    state_rate_hz_ = settings.dds.state_rate_hz;
  }
}

std::vector<hal::TelemetryConsumer*> HilDeployment::telemetry_consumers() {
  if (!state_) return {};
  state_->configure();
  return {state_.get()};
}

std::vector<std::pair<std::string, double>> HilDeployment::statistics() const {
  std::vector<std::pair<std::string, double>> s;
  const fri::FriClientCounters& c = arm_.counters();
  const hal::LatencyHistogram& rt = arm_.round_trip();
  s.emplace_back("fri_round_trip_median_us", hal::to_micros(rt.median_ns()));
  s.emplace_back("fri_round_trip_p99_us", hal::to_micros(rt.p99_ns()));
  s.emplace_back("fri_round_trip_max_us", hal::to_micros(rt.max_ns()));
  s.emplace_back("fri_states_received", static_cast<double>(c.received));
  s.emplace_back("fri_discarded_at_activation", static_cast<double>(c.discarded_at_activation));
  s.emplace_back("fri_answers", static_cast<double>(c.answers));
  s.emplace_back("fri_answers_late", static_cast<double>(c.late));
  s.emplace_back("fri_answers_missed", static_cast<double>(c.missed));
  s.emplace_back("fri_states_stale", static_cast<double>(c.stale));
  s.emplace_back("fri_states_duplicate", static_cast<double>(c.duplicate));
  s.emplace_back("fri_states_reordered", static_cast<double>(c.reordered));
  s.emplace_back("fri_period_mismatch", static_cast<double>(c.period_mismatch));
  // What the robot did and what the client put on the wire in its place (docs/command-limits.md).
  s.emplace_back("fri_robot_held", static_cast<double>(c.robot_held));
  s.emplace_back("fri_answers_superseded", static_cast<double>(c.superseded));
  s.emplace_back("fri_sequence_jumps", static_cast<double>(c.sequence_jumps));
  s.emplace_back("fri_resyncs", static_cast<double>(c.resyncs));
  s.emplace_back("fri_wrong_reflected_seq", static_cast<double>(c.wrong_reflected_seq));
  s.emplace_back("fri_guard_holds", static_cast<double>(c.guard_holds));
  s.emplace_back("fri_expired_holds", static_cast<double>(c.expired_holds));
  s.emplace_back("fri_inhibit_holds", static_cast<double>(c.inhibit_holds));
  s.emplace_back("fri_fault_holds", static_cast<double>(c.fault_holds));
  s.emplace_back("fri_silent", static_cast<double>(c.silent));
  s.emplace_back("fri_implausible_states", static_cast<double>(c.implausible));
  s.emplace_back("fri_send_errors", static_cast<double>(c.send_errors));
  s.emplace_back("fri_receive_errors", static_cast<double>(c.receive_errors));
  s.emplace_back("fri_rearms", static_cast<double>(c.rearms));
  const hal::StreamCounters& w = arm_.wire_counters();
  s.emplace_back("fri_wire_checked", static_cast<double>(w.checked));
  s.emplace_back("fri_wire_violations", static_cast<double>(w.violations));
  s.emplace_back("fri_wire_braked", static_cast<double>(w.braked));
  s.emplace_back("fri_wire_rebased", static_cast<double>(w.rebased));
  s.emplace_back("fri_time_sync_backwards", static_cast<double>(arm_.time_sync().backwards()));
  s.emplace_back("fri_time_sync_outliers", static_cast<double>(arm_.time_sync().outliers()));
  s.emplace_back("fri_time_sync_steps", static_cast<double>(arm_.time_sync().steps()));
  s.emplace_back("fri_discarded_stamps", static_cast<double>(arm_.discarded_stamps()));
  for (std::size_t r = 1; r < fri::kRejectCount; ++r) {
    s.emplace_back(std::string("fri_rejected_") + fri::to_string(static_cast<fri::Reject>(r)),
                   static_cast<double>(c.rejected.by_reason[r]));
  }
  for (std::size_t f = 0; f < fri::kClientFaultCount; ++f) {
    s.emplace_back(std::string("fri_fault_") + fri::to_string(static_cast<fri::ClientFault>(f)),
                   static_cast<double>(c.faults[f]));
  }
  // The live state (drivers/dds/README.md): read after the telemetry thread has ended.
  s.emplace_back("dds_state_rate_hz", state_rate_hz_);
  s.emplace_back("dds_state_published", state_ ? static_cast<double>(state_->published()) : 0.0);
  s.emplace_back("dds_state_failed", state_ ? static_cast<double>(state_->failed()) : 0.0);
  if (can_ball_) {
    can_statistics(*can_ball_, s);
    return s;
  }
  const dds::SampleCounters& d = dds_ball_->counters();
  for (std::size_t v = 0; v < static_cast<std::size_t>(dds::Verdict::kCount); ++v) {
    s.emplace_back(std::string("dds_ball_") + dds::to_string(static_cast<dds::Verdict>(v)),
                   static_cast<double>(d.by_verdict[v]));
  }
  s.emplace_back("ball_samples_accepted", static_cast<double>(d.count(dds::Verdict::kAccepted)));
  s.emplace_back("dds_ball_last_age_us", hal::to_micros(d.last_age_ns));
  // Capture to receipt, on the HAL clock: the camera's latency plus the transport's.
  s.emplace_back("ball_sample_age_median_us", hal::to_micros(d.age.median_ns()));
  s.emplace_back("ball_sample_age_p99_us", hal::to_micros(d.age.p99_ns()));
  s.emplace_back("ball_sample_age_max_us", hal::to_micros(d.age.max_ns()));
  return s;
}

std::vector<std::string> HilDeployment::fault_lines() const { return arm_.fault_lines(); }

cfg::DeploymentEntry hil_deployment_entry() {
  cfg::DeploymentEntry e = hil_section_entry();
  e.make = [](const cfg::Config& config) { return make(kHilName, config); };
  return e;
}

cfg::DeploymentEntry lab_deployment_entry() {
  cfg::DeploymentEntry e = lab_section_entry();
  e.make = [](const cfg::Config& config) { return make(kLabName, config); };
  return e;
}

}  // namespace juggler::hil
