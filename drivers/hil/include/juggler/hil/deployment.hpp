#pragma once
// The `hil` and `lab` deployments' factory: the FRI client as the arm, the DDS ball source, the
// steady clock (CLOCK_MONOTONIC). hil talks to juggler-emulator, lab to a real Sunrise
// controller; the code is the same, only the config differs.
#include <memory>
#include <string>

#include "juggler/dds/ball_source.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/steady_clock.hpp"
#include "juggler/hal/deployment.hpp"
#include "juggler/hil/hil_config.hpp"

namespace juggler::hil {

/// The FRI client as the loop sees it: applies the real-time settings on the loop's thread at its
/// first `await_state` (after the telemetry thread exists, so that thread stays ordinary), then
/// forwards every call. With `enforce`, a failure there is reported once on stderr and the call
/// returns kError (the supervisor stops); with `try` it is reported and the run goes on.
class RealtimeArm final : public hal::Arm {
 public:
  RealtimeArm(fri::FriClient& inner, const RealtimeSettings& settings) noexcept
      : inner_(inner), settings_(settings) {}
  void configure() override { inner_.configure(); }
  void activate() override { inner_.activate(); }
  void deactivate() override { inner_.deactivate(); }
  [[nodiscard]] hal::Status await_state(hal::ArmState& out, hal::Nanos deadline) noexcept override;
  [[nodiscard]] hal::Status send(const hal::ArmCommand& cmd) noexcept override {
    return inner_.send(cmd);
  }
  [[nodiscard]] hal::Nanos period() const noexcept override { return inner_.period(); }
  /// 1 when the settings were applied without a problem (0 with mode ignore).
  [[nodiscard]] bool realtime_applied() const noexcept { return applied_ok_; }

 private:
  fri::FriClient& inner_;
  RealtimeSettings settings_;
  bool tried_ = false;
  bool applied_ok_ = false;
  bool failed_ = false;
};

class HilDeployment final : public hal::Deployment {
 public:
  /// Builds the client and the source; opens nothing (their configure() does). Throws
  /// std::runtime_error for bad parameters.
  HilDeployment(std::string name, const HilSettings& settings);

  [[nodiscard]] std::string_view backend() const noexcept override { return name_; }
  [[nodiscard]] hal::Arm& arm() noexcept override { return loop_arm_; }
  [[nodiscard]] hal::BallSource& ball() noexcept override { return ball_; }
  [[nodiscard]] const hal::Clock& clock() const noexcept override { return clock_; }
  /// FRI round trip (median, p99, max, us), answers late and missed, datagrams rejected by
  /// reason, stale / duplicate / reordered states, client faults, the DDS sample verdicts and the
  /// age of the last ball sample.
  [[nodiscard]] std::vector<std::pair<std::string, double>> statistics() const override;

  [[nodiscard]] fri::FriClient& fri_client() noexcept { return arm_; }
  [[nodiscard]] dds::DdsBallSource& ball_source() noexcept { return ball_; }

 private:
  std::string name_;
  fri::SteadyClock clock_;
  fri::FriClient arm_;
  RealtimeArm loop_arm_;
  dds::DdsBallSource ball_;
};

/// The registry entries: section reader and factory.
[[nodiscard]] cfg::DeploymentEntry hil_deployment_entry();
[[nodiscard]] cfg::DeploymentEntry lab_deployment_entry();

}  // namespace juggler::hil
