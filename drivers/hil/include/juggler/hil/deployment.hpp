#pragma once
// The `hil` and `lab` deployments' factory: the FRI client as the arm, the ball source over DDS or
// CAN (`ball_transport`), the steady clock (CLOCK_MONOTONIC). hil talks to juggler-emulator, lab to
// a real Sunrise controller; the code is the same, only the config differs.
#include <memory>
#include <string>

#include "juggler/can/ball_source.hpp"
#include "juggler/dds/ball_source.hpp"
#include "juggler/dds/state_publisher.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/hil/hil_config.hpp"
#include "juggler/platform/monotonic_clock.hpp"

namespace juggler::hil {

class HilDeployment final : public hal::Deployment {
 public:
  /// Builds the client and the source; opens nothing (their configure() does). Throws
  /// std::runtime_error for bad parameters.
  HilDeployment(std::string name, const HilSettings& settings);

  [[nodiscard]] std::string_view backend() const noexcept override { return name_; }
  [[nodiscard]] hal::Arm& arm() noexcept override { return arm_; }
  [[nodiscard]] hal::BallSource& ball() noexcept override { return *ball_; }
  [[nodiscard]] const hal::Clock& clock() const noexcept override { return clock_; }
  /// FRI round trip (median, p99, max, us), answers late and missed, datagrams rejected by
  /// reason, stale / duplicate / reordered states, client faults, the ball source's verdicts (DDS
  /// or CAN; CAN also its faults, lost samples, silences), the ball samples' age and the state
  /// publisher's rate, samples published and failed writes.
  [[nodiscard]] std::vector<std::pair<std::string, double>> statistics() const override;
  /// The FRI client's lines for latched faults that need more than a name.
  [[nodiscard]] std::vector<std::string> fault_lines() const override;
  /// The DDS state publisher when `dds.state_rate_hz` > 0 (with either ball transport), opened
  /// here (domain, participant, writer); throws std::runtime_error naming the DDS call or the
  /// interface, which the composition root reports as a configure failure.
  [[nodiscard]] std::vector<hal::TelemetryConsumer*> telemetry_consumers() override;
  /// "DDS topic T, domain D, interface I" or "CAN on I".
  [[nodiscard]] std::string ball_source_description() const override { return ball_description_; }

  [[nodiscard]] fri::FriClient& fri_client() noexcept { return arm_; }
  /// The ball source of the configured transport; the other is nullptr.
  [[nodiscard]] dds::DdsBallSource* dds_ball_source() noexcept { return dds_ball_.get(); }
  [[nodiscard]] can::CanBallSource* can_ball_source() noexcept { return can_ball_.get(); }

 private:
  std::string name_;
  platform::MonotonicClock clock_;
  fri::FriClient arm_;
  std::unique_ptr<dds::DdsBallSource> dds_ball_;
  std::unique_ptr<can::CanBallSource> can_ball_;
  hal::BallSource* ball_ = nullptr;
  std::string ball_description_;
  std::unique_ptr<dds::DdsStatePublisher> state_;  ///< nullptr: the state is not published
  double state_rate_hz_ = 0.0;
};

/// The registry entries: section reader and factory.
[[nodiscard]] cfg::DeploymentEntry hil_deployment_entry();
[[nodiscard]] cfg::DeploymentEntry lab_deployment_entry();

}  // namespace juggler::hil
