#include "juggler/hil/deployment.hpp"

#include "juggler/hal/fields.hpp"

namespace juggler::hil {
namespace {

std::unique_ptr<hal::Deployment> make(const std::string& name, const cfg::Config& config) {
  return std::make_unique<HilDeployment>(name, cfg::backend_settings<HilSettings>(config));
}

// The CAN source's figures (docs/can.md, "Counters"): every verdict, every fault, the rest.
void can_statistics(const can::CanBallSource& b, hal::Figures& s) {
  const can::AssemblerCounters& c = b.counters();
  const can::SourceCounters& k = b.source_counters();
  hal::append_fields(s, "can_ball_", c);
  s.emplace_back("ball_samples_accepted", static_cast<double>(c.count(can::Verdict::kAccepted)));
  hal::append_fields(s, "can_", k);
  s.emplace_back("can_ball_age_at_send_median_us", hal::to_micros(c.age.median_ns()));
  s.emplace_back("can_ball_age_at_send_max_us", hal::to_micros(c.age.max_ns()));
  // Capture to the loop's poll, on the HAL clock: the camera's latency, the bus, the socket.
  s.emplace_back("ball_sample_age_median_us", hal::to_micros(k.age_at_poll.median_ns()));
  s.emplace_back("ball_sample_age_p99_us", hal::to_micros(k.age_at_poll.p99_ns()));
  s.emplace_back("ball_sample_age_max_us", hal::to_micros(k.age_at_poll.max_ns()));
}

}  // namespace

HilDeployment::HilDeployment(std::string name, const HilSettings& settings)
    : name_(std::move(name)), arm_(settings.fri, clock_) {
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
  hal::Figures s;
  const fri::FriClientCounters& c = arm_.counters();
  const hal::LatencyHistogram& rt = arm_.round_trip();
  s.emplace_back("fri_round_trip_median_us", hal::to_micros(rt.median_ns()));
  s.emplace_back("fri_round_trip_p99_us", hal::to_micros(rt.p99_ns()));
  s.emplace_back("fri_round_trip_max_us", hal::to_micros(rt.max_ns()));
  // What the robot did and what the client put on the wire in its place (docs/command-limits.md).
  hal::append_fields(s, "fri_", c);
  hal::append_fields_of(s, "fri_wire_",
                        [&](auto&& f) { hal::for_each_wire_field(arm_.wire_counters(), f); });
  s.emplace_back("fri_time_sync_backwards", static_cast<double>(arm_.time_sync().backwards()));
  s.emplace_back("fri_time_sync_outliers", static_cast<double>(arm_.time_sync().outliers()));
  s.emplace_back("fri_time_sync_steps", static_cast<double>(arm_.time_sync().steps()));
  s.emplace_back("fri_discarded_stamps", static_cast<double>(arm_.discarded_stamps()));
  // The live state (drivers/dds/README.md): read after the telemetry thread has ended.
  s.emplace_back("dds_state_rate_hz", state_rate_hz_);
  s.emplace_back("dds_state_published", state_ ? static_cast<double>(state_->published()) : 0.0);
  s.emplace_back("dds_state_failed", state_ ? static_cast<double>(state_->failed()) : 0.0);
  if (can_ball_) {
    can_statistics(*can_ball_, s);
    return s;
  }
  const dds::SampleCounters& d = dds_ball_->counters();
  hal::append_fields(s, "dds_ball_", d);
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
