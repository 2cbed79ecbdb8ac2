#pragma once
// Test-only HAL backends: an arm that follows its commands exactly and a scripted ball source.
#include <cmath>
#include <limits>

#include "juggler/hal/interfaces.hpp"

namespace juggler::testing {

class FakeClock final : public hal::Clock {
 public:
  hal::Nanos now() const noexcept override { return t; }
  hal::Nanos t = 0;
};

/// Follows each command exactly, one period later. Knobs turn faults on.
class FakeArm final : public hal::Arm {
 public:
  FakeArm(FakeClock& clock, hal::Nanos period, const hal::Vec7& q0)
      : clock_(clock), period_(period) {
    state_ = {};
    state_.q_rad = q0;
    state_.q_commanded_rad = q0;
    state_.q_commanded_prev_rad = q0;
    position_before_ = position_now_ = q0;
    state_.session = hal::SessionState::kCommandingActive;
    state_.quality = hal::ConnectionQuality::kExcellent;
    state_.safety = hal::SafetyState::kNormal;
    state_.operation_mode = hal::OperationMode::kAutomatic;
  }
  hal::Status await_state(hal::ArmState& out, hal::Nanos) noexcept override {
    clock_.t += period_;
    // One call is one robot period: what it commands this period is the last command it took.
    position_before_ = position_now_;
    position_now_ = state_.q_commanded_rad;
    if (timeouts > 0) {
      --timeouts;
      return hal::Status::kTimeout;
    }
    if (timeout_next) {
      timeout_next = false;
      return hal::Status::kTimeout;
    }
    // A robot that sent `skip_seq` messages we never saw (we stalled): its periods passed.
    clock_.t += static_cast<hal::Nanos>(skip_seq) * period_;
    state_.seq += 1 + skip_seq;
    skip_seq = 0;
    state_.stamp_ns = clock_.t;
    state_.q_rad = state_.q_commanded_rad;
    state_.q_rad[0] += lag_rad;  // a servo that does not follow
    state_.session = session;
    state_.safety = safety;
    state_.operation_mode = operation_mode;
    state_.q_commanded_prev_rad = position_before_;
    out = state_;
    if (nan_next) {
      out.q_rad[2] = std::numeric_limits<double>::quiet_NaN();
      nan_next = false;
    }
    return hal::Status::kOk;
  }
  hal::Status send(const hal::ArmCommand& cmd) noexcept override {
    ++sent;
    if (cmd.reflected_seq != state_.seq) return hal::Status::kRejected;
    last = cmd;
    if (hold_next > 0) {  // the answer came too late: the robot holds this period
      --hold_next;
      return hal::Status::kOk;
    }
    state_.q_commanded_rad = cmd.q_rad;
    return hal::Status::kOk;
  }
  hal::Nanos period() const noexcept override { return period_; }

  bool timeout_next = false;
  int timeouts = 0;  ///< this many timeouts in a row
  bool nan_next = false;
  double lag_rad = 0.0;
  int hold_next = 0;           ///< this many answers are not applied (the robot holds)
  std::uint32_t skip_seq = 0;  ///< the next state's counter jumps by this many more
  hal::SessionState session = hal::SessionState::kCommandingActive;
  hal::SafetyState safety = hal::SafetyState::kNormal;
  hal::OperationMode operation_mode = hal::OperationMode::kAutomatic;
  long sent = 0;
  hal::ArmCommand last{};

 private:
  FakeClock& clock_;
  hal::Nanos period_;
  hal::ArmState state_{};
  hal::Vec7 position_now_{}, position_before_{};  // the robot's commanded position per period
};

/// A ball dropped above the paddle, observed at `rate` while `visible`, bouncing elastically off
/// the plane z = floor so that it stays in play.
class FakeBall final : public hal::BallSource {
 public:
  FakeBall(const FakeClock& clock, double x, double y, double z, double floor_z)
      : clock_(clock), p_{x, y, z}, floor_(floor_z) {}
  int poll(std::span<hal::BallObservation> out) noexcept override {
    const double t = hal::to_seconds(clock_.now());
    // Integrate the true ball up to now.
    while (t_ + 1e-4 <= t) {
      v_z_ -= 9.81 * 1e-4;
      p_[2] += v_z_ * 1e-4;
      if (p_[2] < floor_ && v_z_ < 0) v_z_ = -v_z_;
      t_ += 1e-4;
    }
    if (!visible || out.empty() || t < next_) return 0;
    next_ += 0.005;
    out[0].capture_stamp_ns = clock_.now();
    out[0].seq = ++seq_;
    out[0].position_m = hal::Vec3::from(Eigen::Vector3d(p_[0], p_[1], p_[2]));
    out[0].sigma_m = 0.0015f;
    return 1;
  }
  bool visible = true;

 private:
  const FakeClock& clock_;
  double p_[3];
  double floor_;
  double v_z_ = 0.0;
  double t_ = 0.0;
  double next_ = 0.0;
  std::uint32_t seq_ = 0;
};

}  // namespace juggler::testing
