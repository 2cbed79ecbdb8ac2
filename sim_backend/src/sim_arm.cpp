#include "juggler/sim/sim_arm.hpp"

#include <optional>

#include "juggler/core/alloc_guard.hpp"

namespace juggler::sim {

SimArm::SimArm(Plant& plant, SimClock& clock, SimCamera* camera, hal::Nanos end_ns) noexcept
    : plant_(plant),
      clock_(clock),
      camera_(camera),
      end_ns_(end_ns),
      q_cmd_(plant.q_command()),
      q_tracked_prev_(plant.q_command()) {}

hal::Status SimArm::await_state(hal::ArmState& out, hal::Nanos /*deadline*/) noexcept {
  if (shutdown_) return hal::Status::kShutdown;
  if (started_) {
    if (end_ns_ >= 0 && plant_.time_ns() >= end_ns_) {
      shutdown_ = true;
      return hal::Status::kShutdown;
    }
    if (!command_fresh_) ++stats_.held;
    command_fresh_ = false;
    q_tracked_prev_ = plant_.q_command();
    plant_.set_command(q_cmd_);
    // Simbody allocates inside a step: counted apart (`plant_heap_allocations`), so the loop's
    // count means exactly the core and the drivers. MuJoCo does not: its steps count with the
    // loop's, which must stay 0.
    std::optional<core::alloc::Exempt> plant_allocates;
    if (plant_.allocates_in_step()) plant_allocates.emplace();
    if (!plant_.step()) {  // the plant's fault latched (Plant::fault names it)
      shutdown_ = true;
      return hal::Status::kError;
    }
  }
  started_ = true;
  clock_.set(plant_.time_ns());
  if (camera_ != nullptr) camera_->on_step(plant_.time_ns(), plant_.truth().ball_position_m);
  ++seq_;
  ++stats_.states;
  fill(out);
  return hal::Status::kOk;
}

hal::Status SimArm::send(const hal::ArmCommand& cmd) noexcept {
  if (!started_ || shutdown_ || cmd.reflected_seq != seq_) {
    ++stats_.rejected_seq;
    return hal::Status::kRejected;
  }
  const auto q = cmd.q_rad.map();
  if (!q.allFinite()) {
    ++stats_.rejected_nonfinite;
    return hal::Status::kRejected;
  }
  q_cmd_ = q;
  command_fresh_ = true;
  ++stats_.commands;
  return hal::Status::kOk;
}

void SimArm::fill(hal::ArmState& out) const noexcept {
  out.stamp_ns = plant_.time_ns();
  out.seq = seq_;
  out.receive_ns = out.stamp_ns;  // lock-step: it "arrives" as the plant reaches it
  out.q_rad.map() = plant_.q();
  out.tau_measured_Nm.map() = plant_.tau();
  out.tau_external_Nm = hal::Vec7::zero();
  out.q_commanded_rad.map() = plant_.q_command();
  out.q_commanded_prev_rad.map() = q_tracked_prev_;
  out.session = hal::SessionState::kCommandingActive;
  out.quality = hal::ConnectionQuality::kExcellent;
  out.safety = hal::SafetyState::kNormal;
  out.operation_mode = hal::OperationMode::kAutomatic;  // no speed cap, as in AUT
}

}  // namespace juggler::sim
