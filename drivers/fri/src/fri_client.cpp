// FRI 1.x client. See fri_client.hpp and drivers/fri/README.md for the rules.
#include "juggler/fri/fri_client.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace juggler::fri {
namespace {

hal::SessionState to_hal(Session s) noexcept {
  switch (s) {
    case Session::kIdle: return hal::SessionState::kIdle;
    case Session::kMonitoringWait: return hal::SessionState::kMonitoringWait;
    case Session::kMonitoringReady: return hal::SessionState::kMonitoringReady;
    case Session::kCommandingWait: return hal::SessionState::kCommandingWait;
    case Session::kCommandingActive: return hal::SessionState::kCommandingActive;
  }
  return hal::SessionState::kIdle;
}

hal::ConnectionQuality to_hal(Quality q) noexcept {
  switch (q) {
    case Quality::kPoor: return hal::ConnectionQuality::kPoor;
    case Quality::kFair: return hal::ConnectionQuality::kFair;
    case Quality::kGood: return hal::ConnectionQuality::kGood;
    case Quality::kExcellent: return hal::ConnectionQuality::kExcellent;
  }
  return hal::ConnectionQuality::kPoor;
}

hal::SafetyState to_hal(Safety s) noexcept {
  switch (s) {
    case Safety::kNormal: return hal::SafetyState::kNormal;
    case Safety::kStopLevel0: return hal::SafetyState::kEmergencyStop;
    case Safety::kStopLevel1:
    case Safety::kStopLevel2: return hal::SafetyState::kSafetyStop;
  }
  return hal::SafetyState::kEmergencyStop;
}

void copy_joints(hal::Vec7& out, const Joints& in, bool present, int n) noexcept {
  for (int i = 0; i < 7; ++i) {
    out.v[i] = (present && i < n) ? in[static_cast<std::size_t>(i)] : 0.0;
  }
}

}  // namespace

const char* to_string(ClientFault f) noexcept {
  switch (f) {
    case ClientFault::kExternalTorque: return "external_torque";
    case ClientFault::kQualityLow: return "quality_low";
    case ClientFault::kSessionLost: return "session_lost";
    case ClientFault::kRobotSafety: return "robot_safety";
    case ClientFault::kNonFiniteCommand: return "non_finite_command";
    case ClientFault::kCount: break;
  }
  return "unknown";
}

FriClient::FriClient(FriClientParams params, const hal::Clock& clock)
    : params_(std::move(params)),
      clock_(clock),
      period_ns_(hal::to_nanos(params_.send_period_s)),
      sync_(params_.time_sync) {}

void FriClient::configure() {
  const int n = params_.n_joints;
  if (n < 1 || n > kMaxJoints) {
    throw std::runtime_error("fri: n_joints must be 1.." + std::to_string(kMaxJoints));
  }
  if (period_ns_ <= 0) throw std::runtime_error("fri: send_period_s must be positive");
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (!(params_.q_min_rad[j] + params_.clamp_margin_rad <
          params_.q_max_rad[j] - params_.clamp_margin_rad)) {
      throw std::runtime_error("fri: joint " + std::to_string(i + 1) +
                               " limits (minus the clamp margin) are empty");
    }
    if (!(params_.tau_external_trip_Nm[j] > 0.0)) {
      throw std::runtime_error("fri: tau_external_trip_Nm must be positive");
    }
  }
  controller_ = make_endpoint(params_.controller_address, params_.controller_port);
  socket_.open(make_endpoint(params_.local_address, params_.local_port));
  reply_to_ = controller_;
  have_newest_ = have_last_ = false;
  newest_delivered_ = last_answered_ = true;
  prev_session_ = Session::kIdle;
  was_commanding_ = inhibited_ = guard_started_ = have_hold_ = false;
  latched_ = {};
  own_seq_ = 0;
  sync_.reset();
}

void FriClient::activate() {
  // Whatever queued up since configure() (the controller sends from the moment it starts; memory
  // locking and set-up take a while) is old, and once the socket buffer is full it is the *newest*
  // that the kernel drops: answering the last queued message would answer one sent long ago.
  // Discard the backlog; the first state delivered arrived after activation.
  for (;;) {
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = false;
    hal::Nanos age_ns = 0;
    if (socket_.receive(rx_, size, from, truncated, age_ns) != UdpSocket::Io::kOk) break;
    ++counters_.discarded_at_activation;
  }
  active_ = true;
}

void FriClient::deactivate() { active_ = false; }

void FriClient::raise(ClientFault f) noexcept {
  auto& latched = latched_[static_cast<std::size_t>(f)];
  if (!latched) ++counters_.faults[static_cast<std::size_t>(f)];
  latched = true;
}

bool FriClient::any_fault() const noexcept {
  for (const bool b : latched_) {
    if (b) return true;
  }
  return false;
}

void FriClient::rearm() noexcept {
  ++counters_.rearms;
  inhibited_ = false;
  latched_ = {};
  if (have_last_ && last_.has_ipo_q) hold_q_ = last_.ipo_q;
}

void FriClient::accept(const MonitorMsg& m, hal::Nanos receive_ns) noexcept {
  ++counters_.received;
  if (have_newest_) {
    const auto ahead = static_cast<std::int32_t>(m.seq - newest_.seq);
    if (ahead == 0) {
      ++counters_.duplicate;
      return;
    }
    if (ahead < 0) {
      ++counters_.reordered;
      return;
    }
    if (!newest_delivered_) {
      ++counters_.stale;
      ++counters_.missed;
    }
  }
  newest_ = m;
  newest_receive_ns_ = receive_ns;
  have_newest_ = true;
  newest_delivered_ = false;
}

hal::Status FriClient::await_state(hal::ArmState& out, hal::Nanos deadline) noexcept {
  if (!socket_.is_open()) return hal::Status::kError;
  for (;;) {
    // Drain everything waiting; keep the newest.
    for (;;) {
      std::size_t size = 0;
      Endpoint from{};
      bool truncated = false;
      hal::Nanos age_ns = 0;
      const auto io = socket_.receive(rx_, size, from, truncated, age_ns);
      if (io == UdpSocket::Io::kWouldBlock) break;
      if (io == UdpSocket::Io::kError) {
        ++counters_.receive_errors;
        return hal::Status::kError;
      }
      const hal::Nanos receive_ns = clock_.now() - age_ns;
      if (from.address_be != controller_.address_be ||
          (controller_.port != 0 && from.port != controller_.port)) {
        counters_.rejected.count(Reject::kWrongSource);
        continue;
      }
      if (truncated) {
        counters_.rejected.count(Reject::kTooLong);
        continue;
      }
      const auto frame = unframe(params_.framing, std::span<const std::uint8_t>(rx_.data(), size));
      if (frame.reject != Reject::kNone) {
        counters_.rejected.count(frame.reject);
        continue;
      }
      MonitorMsg m;
      Reject r = decode_monitor(frame.message, m, params_.n_joints);
      if (r == Reject::kNone && m.session >= Session::kCommandingWait && !m.has_ipo_q) {
        r = Reject::kMissingField;  // we must answer with (or hold against) the interpolator
      }
      if (r != Reject::kNone) {
        counters_.rejected.count(r);
        continue;
      }
      reply_to_ = from;
      accept(m, receive_ns);
    }
    if (have_newest_ && !newest_delivered_) break;
    const hal::Nanos now = clock_.now();
    if (now >= deadline) return hal::Status::kTimeout;
    (void)socket_.wait_readable(deadline - now);
  }

  // Deliver the newest.
  if (have_last_ && !last_answered_) ++counters_.missed;
  last_ = newest_;
  last_receive_ns_ = newest_receive_ns_;
  newest_delivered_ = true;
  have_last_ = true;
  last_answered_ = false;
  ++counters_.delivered;
  const MonitorMsg& m = last_;
  const int n = params_.n_joints;

  if (m.has_send_period && static_cast<hal::Nanos>(m.send_period_ms) * 1'000'000 != period_ns_) {
    ++counters_.period_mismatch;
  }
  hal::Nanos stamp = last_receive_ns_;
  if (m.has_stamp) {
    const hal::Nanos robot_ns =
        static_cast<hal::Nanos>(m.stamp_sec) * hal::kNanosPerSecond + m.stamp_nanosec;
    stamp = sync_.update(robot_ns, last_receive_ns_);
  }

  const bool active_now = m.session == Session::kCommandingActive;
  const bool commanding_states = m.session >= Session::kCommandingWait;
  if (active_now && prev_session_ != Session::kCommandingActive) {
    hold_q_ = m.ipo_q;
    have_hold_ = true;
    if (was_commanding_) {
      inhibited_ = true;  // re-entry: no motion until rearm()
    } else {
      guard_until_ns_ = last_receive_ns_ + hal::to_nanos(params_.startup_guard_s);
      guard_started_ = true;
    }
    was_commanding_ = true;
  }
  if (!active_now && prev_session_ == Session::kCommandingActive && active_) {
    raise(ClientFault::kSessionLost);
  }
  if (active_now && m.quality < Quality::kGood) raise(ClientFault::kQualityLow);
  if (active_now && m.has_safety && m.safety != Safety::kNormal) raise(ClientFault::kRobotSafety);
  if (commanding_states && m.has_tau_external) {
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (std::abs(m.tau_external[j]) > params_.tau_external_trip_Nm[j]) {
        raise(ClientFault::kExternalTorque);
      }
    }
  }
  prev_session_ = m.session;

  out.stamp = stamp;
  out.seq = m.seq;
  copy_joints(out.q, m.q_measured, true, n);
  copy_joints(out.tau_measured, m.tau_measured, m.has_tau_measured, n);
  copy_joints(out.tau_external, m.tau_external, m.has_tau_external, n);
  if (m.has_ipo_q) {
    copy_joints(out.q_commanded, m.ipo_q, true, n);
  } else if (m.has_q_commanded) {
    copy_joints(out.q_commanded, m.q_commanded, true, n);
  } else {
    copy_joints(out.q_commanded, m.q_measured, true, n);
  }
  out.session = to_hal(m.session);
  if (active_now && last_receive_ns_ < guard_until_ns_) out.session = hal::SessionState::kCommandingWait;
  out.quality = to_hal(m.quality);
  out.safety = m.has_safety ? to_hal(m.safety) : hal::SafetyState::kNormal;
  if ((any_fault() || inhibited_) && out.safety == hal::SafetyState::kNormal) {
    out.safety = hal::SafetyState::kSafetyStop;
  }
  return hal::Status::kOk;
}

bool FriClient::transmit(const CommandMsg& c) noexcept {
  const auto region = message_region(params_.framing, tx_);
  const EncodeResult enc = encode_command(c, region);
  if (enc.status != EncodeStatus::kOk) {
    ++counters_.send_errors;
    return false;
  }
  const std::size_t size = frame(params_.framing, tx_, enc.size);
  if (size == 0 ||
      socket_.send_to(std::span<const std::uint8_t>(tx_.data(), size), reply_to_) != UdpSocket::Io::kOk) {
    ++counters_.send_errors;
    return false;
  }
  return true;
}

hal::Status FriClient::send(const hal::ArmCommand& cmd) noexcept {
  if (!socket_.is_open() || !have_last_ || last_answered_) {
    ++counters_.wrong_reflected_seq;
    return hal::Status::kRejected;
  }
  const hal::Nanos now = clock_.now();
  const MonitorMsg& m = last_;
  const int n = params_.n_joints;
  const bool seq_ok = cmd.reflected_seq == m.seq;
  if (!seq_ok) ++counters_.wrong_reflected_seq;
  bool finite = true;
  for (int i = 0; i < n; ++i) finite = finite && std::isfinite(cmd.q.v[i]);
  if (!finite) raise(ClientFault::kNonFiniteCommand);

  last_answered_ = true;
  if (m.session == Session::kIdle) return seq_ok && finite ? hal::Status::kOk : hal::Status::kRejected;

  CommandMsg c;
  c.seq = own_seq_++;
  c.reflected_seq = m.seq;
  c.n_joints = n;
  if (m.session == Session::kCommandingWait) {
    c.has_joint_position = true;
    c.q = m.ipo_q;
    hold_q_ = m.ipo_q;
    have_hold_ = true;
  } else if (m.session == Session::kCommandingActive) {
    c.has_joint_position = true;
    if (!active_ || any_fault() || inhibited_) {
      ++counters_.inhibit_holds;
      c.q = hold_q_;
    } else if (last_receive_ns_ < guard_until_ns_) {
      ++counters_.guard_holds;
      c.q = m.ipo_q;
      hold_q_ = m.ipo_q;
    } else if (!seq_ok) {
      c.q = hold_q_;
    } else if (now - last_receive_ns_ > hal::to_nanos(params_.command_expiry_s)) {
      ++counters_.expired_holds;
      c.q = hold_q_;
    } else {
      bool clamped = false;
      for (int i = 0; i < n; ++i) {
        const auto j = static_cast<std::size_t>(i);
        const double lo = params_.q_min_rad[j] + params_.clamp_margin_rad;
        const double hi = params_.q_max_rad[j] - params_.clamp_margin_rad;
        double q = cmd.q.v[i];
        if (q < lo) {
          q = lo;
          clamped = true;
        } else if (q > hi) {
          q = hi;
          clamped = true;
        }
        c.q[j] = q;
      }
      if (clamped) ++counters_.clamped;
      hold_q_ = c.q;
    }
  }
  const bool sent = transmit(c);
  const hal::Nanos latency = clock_.now() - last_receive_ns_;
  round_trip_.add(latency);
  if (latency > period_ns_) ++counters_.late;
  if (!sent) return hal::Status::kError;
  ++counters_.answers;
  return seq_ok && finite ? hal::Status::kOk : hal::Status::kRejected;
}

}  // namespace juggler::fri
