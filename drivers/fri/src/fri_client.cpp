// FRI 1.x client. See fri_client.hpp, drivers/fri/README.md and docs/protocol.md for the rules,
// docs/command-limits.md ("The wire") for what the robot receives on every path.
#include "juggler/fri/fri_client.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "juggler/fri/send_period.hpp"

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

hal::OperationMode to_hal(OperationMode m) noexcept {
  switch (m) {
    case OperationMode::kT1: return hal::OperationMode::kT1;
    case OperationMode::kT2: return hal::OperationMode::kT2;
    case OperationMode::kAutomatic: return hal::OperationMode::kAutomatic;
  }
  return hal::OperationMode::kUnknown;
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

hal::Vec7 to_vec(const Joints& j) noexcept {
  hal::Vec7 v;
  for (std::size_t i = 0; i < 7; ++i) v[i] = j[i];
  return v;
}

/// The position the robot commands in the period of `m`: its interpolator's, else the commanded
/// joint position field, else (monitoring without either) the measured one.
const Joints& robot_position(const MonitorMsg& m) noexcept {
  if (m.has_ipo_q) return m.ipo_q;
  if (m.has_q_commanded) return m.q_commanded;
  return m.q_measured;
}

// A reported interpolator position may differ from a limit or a reachable one by rounding only.
constexpr double kPlausibleTolerance_rad = 1e-6;
// Measured positions lag and overshoot the interpolator (tracking error, impacts): the check is a
// glitch detector, with room for a real servo: this far beyond a limit, twice a joint's speed.
constexpr double kMeasuredBeyondLimit_rad = 0.05;
constexpr double kMeasuredSpeedFactor = 2.0;
constexpr double kMeasuredTolerance_rad = 1e-3;

std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", s);
  return text;
}

}  // namespace

const char* to_string(ClientFault f) noexcept {
  switch (f) {
    case ClientFault::kExternalTorque: return "external_torque";
    case ClientFault::kQualityLow: return "quality_low";
    case ClientFault::kSessionLost: return "session_lost";
    case ClientFault::kRobotSafety: return "robot_safety";
    case ClientFault::kNonFiniteCommand: return "non_finite_command";
    case ClientFault::kPeriodMismatch: return "period_mismatch";
    case ClientFault::kImplausibleState: return "implausible_state";
    case ClientFault::kWireViolation: return "wire_violation";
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
  const hal::Nanos period_ns = send_period_ns(params_.send_period_s);
  if (period_ns == 0) {
    throw std::runtime_error(
        "fri: send_period_s must be a whole number of milliseconds in 1-100 ms, got " +
        std::to_string(params_.send_period_s) + " s");
  }
  period_ns_ = period_ns;
  if (params_.controller_port == 0) {
    throw std::runtime_error(
        "fri: controller_port must be the controller's FRI port (not 0): only that endpoint is "
        "heard "
        "and answered");
  }
  if (!(params_.velocity_scale > 0.0 && params_.velocity_scale <= 1.0) ||
      !(params_.acceleration_scale > 0.0 && params_.acceleration_scale <= 1.0)) {
    throw std::runtime_error("fri: velocity_scale and acceleration_scale must be in (0, 1]");
  }
  hal::StreamLimits limits{};
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (!(params_.q_min_rad[j] + params_.clamp_margin_rad <
          params_.q_max_rad[j] - params_.clamp_margin_rad)) {
      throw std::runtime_error("fri: joint " + std::to_string(i + 1) +
                               " limits (minus the clamp margin) are empty");
    }
    if (!(params_.qd_max_rad_s[j] > 0.0) || !(params_.qdd_max_rad_s2[j] > 0.0)) {
      throw std::runtime_error("fri: joint " + std::to_string(i + 1) +
                               " needs positive velocity and acceleration limits");
    }
    if (!(params_.tau_external_trip_Nm[j] > 0.0)) {
      throw std::runtime_error("fri: tau_external_trip_Nm must be positive");
    }
    limits.lo_rad[j] = params_.q_min_rad[j] + params_.clamp_margin_rad;
    limits.hi_rad[j] = params_.q_max_rad[j] - params_.clamp_margin_rad;
    limits.v_max_rad_s[j] = params_.qd_max_rad_s[j] * params_.velocity_scale;
    limits.a_max_rad_s2[j] = params_.qdd_max_rad_s2[j] * params_.acceleration_scale;
  }
  // Joints beyond n_joints are never on the wire; give them a band the zeros sit in.
  for (int i = n; i < kMaxJoints; ++i) {
    const auto j = static_cast<std::size_t>(i);
    limits.lo_rad[j] = -1.0;
    limits.hi_rad[j] = 1.0;
    limits.v_max_rad_s[j] = limits.a_max_rad_s2[j] = 1.0;
  }
  wire_ = hal::StreamMonitor(limits, hal::to_seconds(period_ns_));
  // A forward jump of more than a second of periods is not a lost stretch of messages.
  max_jump_ =
      static_cast<std::uint32_t>(std::max<hal::Nanos>(1, hal::kNanosPerSecond / period_ns_));
  controller_ = make_endpoint(params_.controller_address, params_.controller_port);
  // A kernel receive stamp older than a few periods (or from the future) is not an age this
  // link can have: discarded (the datagram counts as received now) and counted.
  socket_.set_max_stamp_age(kMaxStampAgePeriods * period_ns_);
  socket_.open(make_endpoint(params_.local_address, params_.local_port));
  have_newest_ = have_last_ = have_answered_ = false;
  newest_delivered_ = last_answered_ = true;
  newest_prev_known_ = false;
  candidate_run_ = 0;
  intervals_filled_ = stamp_intervals_filled_ = 0;
  arrival_off_windows_ = stamp_off_windows_ = 0;
  measured_period_ns_ = stamped_period_ns_ = 0;
  prev_session_ = Session::kIdle;
  was_commanding_ = inhibited_ = false;
  latched_ = {};
  implausible_joint_ = -1;
  own_seq_ = 0;
  sync_.reset();
}

void FriClient::activate() {
  // Whatever queued up since configure() (the controller sends from the moment it starts; memory
  // locking and set-up take a while) is old, and once the socket buffer is full it is the *newest*
  // that the kernel drops: answering the last queued message would answer one sent long ago.
  // Discard the backlog; the first state delivered arrived after activation.
  counters_.discarded_at_activation += socket_.discard_pending();
  if (params_.connect_timeout_s > 0.0) wait_for_controller();
  active_ = true;
}

void FriClient::wait_for_controller() {
  const std::string listening = to_string(socket_.local());
  const std::string expected = to_string(controller_);
  std::fprintf(stderr,
               "fri: listening on %s for the controller at %s (waiting up to %.1f s for its first "
               "monitoring message)\n",
               listening.c_str(), expected.c_str(), params_.connect_timeout_s);
  const RejectCounters before = counters_.rejected;
  const hal::Nanos deadline = clock_.now() + hal::to_nanos(params_.connect_timeout_s);
  for (;;) {
    if (!drain()) {
      throw std::runtime_error("fri: receive failed on " + listening +
                               " while waiting for the controller at " + expected);
    }
    if (state_pending()) return;
    const hal::Nanos now = clock_.now();
    if (now >= deadline) break;
    (void)socket_.wait_readable(deadline - now);
  }
  // What arrived instead, by reason: the operator's first clue (a wrong port, address or framing).
  std::string instead;
  const auto add = [&instead](std::uint64_t n, const std::string& what) {
    if (n == 0) return;
    instead += (instead.empty() ? "" : ", ") + std::to_string(n) +
               (n == 1 ? " datagram " : " datagrams ") + what;
  };
  const auto since = [&](Reject r) { return counters_.rejected[r] - before[r]; };
  add(since(Reject::kWrongSource), "from " + to_string(last_wrong_source_) +
                                       " (not the configured controller address and port)");
  for (std::size_t r = 1; r < kRejectCount; ++r) {
    const auto reason = static_cast<Reject>(r);
    if (reason == Reject::kWrongSource) continue;
    add(since(reason), std::string("from the controller rejected: ") + to_string(reason));
  }
  if (instead.empty() && counters_.received > 0)
    instead = "only duplicates or out-of-sequence messages";
  throw std::runtime_error("fri: no monitoring message from the controller at " + expected +
                           " in " + seconds_text(params_.connect_timeout_s) + " s on " + listening +
                           "; arrived instead: " + (instead.empty() ? "nothing" : instead));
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

bool FriClient::silenced() const noexcept {
  return fault_latched(ClientFault::kPeriodMismatch) ||
         fault_latched(ClientFault::kImplausibleState);
}

void FriClient::rearm() noexcept {
  ++counters_.rearms;
  inhibited_ = false;
  latched_ = {};
}

void FriClient::accept(const MonitorMsg& m, hal::Nanos receive_ns) noexcept {
  ++counters_.received;
  bool prev_known = false;
  const MonitorMsg* prev = nullptr;  // the message this one follows in sequence, if known
  std::uint32_t periods = 0;
  if (have_newest_) {
    const std::int64_t ahead = static_cast<std::int32_t>(m.seq - newest_.seq);
    const auto bound = static_cast<std::int64_t>(max_jump_);
    if (ahead == 0) {
      ++counters_.duplicate;
      return;
    }
    if (ahead > bound || ahead < -bound) {
      // Off the sequence: one datagram far ahead must not lock the genuine controller out, so it
      // is followed only once kResyncRun consecutive messages confirm it (a controller restart).
      candidate_run_ = (candidate_run_ > 0 && m.seq == candidate_seq_ + 1) ? candidate_run_ + 1 : 1;
      candidate_seq_ = m.seq;
      if (candidate_run_ < kResyncRun) {
        ++counters_.sequence_jumps;
        return;
      }
      ++counters_.resyncs;
      candidate_run_ = 0;
    } else if (ahead < 0) {
      ++counters_.reordered;
      return;
    } else {
      prev = &newest_;
      periods = static_cast<std::uint32_t>(ahead);
      prev_known = ahead == 1;
      if (prev_known && intervals_filled_ < kPeriodWindow) {
        intervals_[static_cast<std::size_t>(intervals_filled_++)] = receive_ns - newest_receive_ns_;
      }
      if (prev_known && m.has_stamp && newest_.has_stamp &&
          stamp_intervals_filled_ < kPeriodWindow) {
        const auto stamp_of = [](const MonitorMsg& x) {
          return static_cast<hal::Nanos>(x.stamp_sec) * hal::kNanosPerSecond + x.stamp_nanosec;
        };
        stamp_intervals_[static_cast<std::size_t>(stamp_intervals_filled_++)] =
            stamp_of(m) - stamp_of(newest_);
      }
    }
    if (!newest_delivered_) {
      ++counters_.stale;
      ++counters_.missed;
    }
  }
  // Every message in sequence is judged, not only the one delivered: a single implausible report
  // superseded before the loop read it (two messages in one drain) must fault all the same.
  check_plausible(m, prev, periods);
  if (prev_known) newest_prev_position_ = robot_position(newest_);
  newest_ = m;
  newest_receive_ns_ = receive_ns;
  newest_prev_known_ = prev_known;
  have_newest_ = true;
  newest_delivered_ = false;
}

void FriClient::check_period(const MonitorMsg& m) noexcept {
  if (m.has_send_period) {
    reported_period_ms_ = m.send_period_ms;
    if (wire_period_ns(m.send_period_ms) != period_ns_) {
      ++counters_.period_mismatch;
      raise(ClientFault::kPeriodMismatch);
    }
  }
  if (m.has_receive_multiplier && m.receive_multiplier != 1) {
    // The robot period would be the send period times the multiplier; not supported.
    reported_multiplier_ = m.receive_multiplier;
    raise(ClientFault::kPeriodMismatch);
  }
  // A window's quantile of intervals: the lower quartile of the controller's own stamps (a
  // controller's stamps are never closer than its period; one that missed periods, as an
  // emulator on a loaded machine does, stamps multiples of it, which the quartile ignores), the
  // median of the arrival times (jitter both ways), which must be off in two windows in a row.
  const auto judge = [this](std::array<hal::Nanos, kPeriodWindow>& window, int& filled,
                            hal::Nanos& measured, int quantile, double tolerance, int& off_windows,
                            int windows_needed) {
    if (filled < kPeriodWindow) return;
    scratch_ = window;
    const auto at = scratch_.begin() + quantile;
    std::nth_element(scratch_.begin(), at, scratch_.end());
    measured = *at;
    filled = 0;
    const double off = std::abs(static_cast<double>(measured - period_ns_));
    off_windows = off > tolerance * static_cast<double>(period_ns_) ? off_windows + 1 : 0;
    if (off_windows >= windows_needed) raise(ClientFault::kPeriodMismatch);
  };
  if (params_.check_arrival_period) {
    judge(intervals_, intervals_filled_, measured_period_ns_, kPeriodWindow / 2, kPeriodTolerance,
          arrival_off_windows_, 2);
  }
  judge(stamp_intervals_, stamp_intervals_filled_, stamped_period_ns_, kPeriodWindow / 4,
        kStampTolerance, stamp_off_windows_, 1);
}

void FriClient::check_plausible(const MonitorMsg& m, const MonitorMsg* prev,
                                std::uint32_t periods) noexcept {
  const int n = params_.n_joints;
  const double T = hal::to_seconds(period_ns_);
  const double dt = T * static_cast<double>(periods);  // robot time since `prev`
  bool implausible = false;
  auto flag = [&](int joint, double value, double change, bool ipo) {
    implausible = true;
    if (implausible_joint_ < 0) {
      implausible_joint_ = joint;
      implausible_value_ = value;
      implausible_change_ = change;
      implausible_ipo_ = ipo;
    }
    raise(ClientFault::kImplausibleState);
  };
  const Joints& p1 = robot_position(m);
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double lo = params_.q_min_rad[j], hi = params_.q_max_rad[j], v = params_.qd_max_rad_s[j];
    if (m.has_ipo_q) {
      if (p1[j] < lo - kPlausibleTolerance_rad || p1[j] > hi + kPlausibleTolerance_rad) {
        flag(i, p1[j], 0.0, true);
      } else if (prev != nullptr) {
        const double change = p1[j] - robot_position(*prev)[j];
        if (std::abs(change) > v * dt + kPlausibleTolerance_rad) flag(i, p1[j], change, true);
      }
    }
    const double q = m.q_measured[j];
    if (q < lo - kMeasuredBeyondLimit_rad || q > hi + kMeasuredBeyondLimit_rad) {
      flag(i, q, 0.0, false);
    } else if (prev != nullptr && std::abs(q - prev->q_measured[j]) >
                                      kMeasuredSpeedFactor * v * dt + kMeasuredTolerance_rad) {
      flag(i, q, q - prev->q_measured[j], false);
    }
  }
  if (implausible) ++counters_.implausible;  // states, not joints
}

bool FriClient::drain() noexcept {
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
      return false;
    }
    const hal::Nanos receive_ns = clock_.now() - age_ns;
    if (!(from == controller_)) {
      counters_.rejected.count(Reject::kWrongSource);
      last_wrong_source_ = from;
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
      r = Reject::kMissingField;  // we must answer with (or brake from) the interpolator
    }
    if (r != Reject::kNone) {
      counters_.rejected.count(r);
      continue;
    }
    accept(m, receive_ns);
  }
  return true;
}

hal::Status FriClient::await_state(hal::ArmState& out, hal::Nanos deadline) noexcept {
  if (!socket_.is_open()) return hal::Status::kError;
  for (;;) {
    if (!drain()) return hal::Status::kError;
    if (state_pending()) break;
    const hal::Nanos now = clock_.now();
    if (now >= deadline) return hal::Status::kTimeout;
    (void)socket_.wait_readable(deadline - now);
  }

  // Deliver the newest, with the robot's positions of its last two periods.
  if (have_last_ && !last_answered_) ++counters_.missed;
  const MonitorMsg& m = newest_;
  const Joints& p1 = robot_position(m);
  const Joints p0 = newest_prev_known_ ? newest_prev_position_ : p1;  // no message: it held
  const bool active_now = m.session == Session::kCommandingActive;

  check_period(m);
  if (have_answered_) {
    // Our last answer with a position: did the robot apply it as sent?
    if (m.seq != answered_seq_ + 1 || p1 != answered_q_) ++counters_.robot_held;
    if (m.seq == answered_seq_ + 1 && newest_receive_ns_ < answered_ns_) ++counters_.superseded;
    have_answered_ = false;
  }

  last_ = newest_;
  last_receive_ns_ = newest_receive_ns_;
  newest_delivered_ = true;
  have_last_ = true;
  last_answered_ = false;
  ++counters_.delivered;
  const int n = params_.n_joints;

  hal::Nanos stamp = last_receive_ns_;
  if (m.has_stamp) {
    const hal::Nanos robot_ns =
        static_cast<hal::Nanos>(m.stamp_sec) * hal::kNanosPerSecond + m.stamp_nanosec;
    stamp = sync_.update(robot_ns, last_receive_ns_);
  }

  if (active_now && prev_session_ != Session::kCommandingActive) {
    if (was_commanding_) {
      inhibited_ = true;  // re-entry: no motion until rearm()
    } else {
      guard_until_ns_ = last_receive_ns_ + hal::to_nanos(params_.startup_guard_s);
    }
    was_commanding_ = true;
  }
  if (!active_now && prev_session_ == Session::kCommandingActive && active_) {
    raise(ClientFault::kSessionLost);
  }
  if (active_now && m.quality < Quality::kGood) raise(ClientFault::kQualityLow);
  if (active_now && m.has_safety && m.safety != Safety::kNormal) raise(ClientFault::kRobotSafety);
  if (m.session >= Session::kCommandingWait && m.has_tau_external) {
    for (int i = 0; i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      if (std::abs(m.tau_external[j]) > params_.tau_external_trip_Nm[j]) {
        raise(ClientFault::kExternalTorque);
      }
    }
  }
  prev_session_ = m.session;
  wire_.rebase(to_vec(p1), to_vec(p0));

  out.stamp_ns = stamp;
  out.seq = m.seq;
  out.receive_ns = last_receive_ns_;
  copy_joints(out.q_rad, m.q_measured, true, n);
  copy_joints(out.tau_measured_Nm, m.tau_measured, m.has_tau_measured, n);
  copy_joints(out.tau_external_Nm, m.tau_external, m.has_tau_external, n);
  copy_joints(out.q_commanded_rad, p1, true, n);
  copy_joints(out.q_commanded_prev_rad, p0, true, n);
  out.session = to_hal(m.session);
  if (active_now && last_receive_ns_ < guard_until_ns_)
    out.session = hal::SessionState::kCommandingWait;
  out.quality = to_hal(m.quality);
  out.safety = m.has_safety ? to_hal(m.safety) : hal::SafetyState::kNormal;
  out.operation_mode =
      m.has_operation_mode ? to_hal(m.operation_mode) : hal::OperationMode::kUnknown;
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
  if (size == 0 || socket_.send_to(std::span<const std::uint8_t>(tx_.data(), size), controller_) !=
                       UdpSocket::Io::kOk) {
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
  for (int i = 0; i < n; ++i) finite = finite && std::isfinite(cmd.q_rad.v[i]);
  if (!finite) raise(ClientFault::kNonFiniteCommand);

  last_answered_ = true;
  if (m.session == Session::kIdle)
    return seq_ok && finite ? hal::Status::kOk : hal::Status::kRejected;
  if (silenced()) {
    // The robot's period or position cannot be trusted: command nothing; it holds by itself.
    ++counters_.silent;
    return hal::Status::kRejected;
  }

  CommandMsg c;
  c.seq = own_seq_++;
  c.reflected_seq = m.seq;
  c.n_joints = n;
  const bool commanding = m.session == Session::kCommandingActive;
  if (m.session == Session::kCommandingWait) {
    c.has_joint_position = true;
    c.q = m.ipo_q;  // plausible: check_plausible() would have silenced us otherwise
  } else if (commanding) {
    c.has_joint_position = true;
    bool take_loop = false;
    if (!active_ || inhibited_) {
      ++counters_.inhibit_holds;
    } else if (any_fault()) {
      ++counters_.fault_holds;
    } else if (last_receive_ns_ < guard_until_ns_) {
      ++counters_.guard_holds;
    } else if (!seq_ok || !finite) {
      // counted above; braked
    } else if (now - last_receive_ns_ > hal::to_nanos(params_.command_expiry_s)) {
      ++counters_.expired_holds;
    } else {
      take_loop = true;
    }
    hal::Vec7 sent;
    if (take_loop) {
      hal::Vec7 q;
      for (std::size_t i = 0; i < 7; ++i) q[i] = static_cast<int>(i) < n ? cmd.q_rad.v[i] : 0.0;
      if (wire_.check(q, sent) != hal::kStreamOk) raise(ClientFault::kWireViolation);
    } else {
      wire_.brake(sent);
    }
    for (std::size_t i = 0; i < 7; ++i) c.q[i] = sent[i];
  }
  const bool sent_ok = transmit(c);
  const hal::Nanos after = clock_.now();
  const hal::Nanos latency = after - last_receive_ns_;
  round_trip_.add(latency);
  if (latency > period_ns_) ++counters_.late;
  if (!sent_ok) return hal::Status::kError;
  ++counters_.answers;
  if (commanding) {
    answered_q_ = c.q;
    answered_seq_ = m.seq;
    answered_ns_ = after;
    have_answered_ = true;
  }
  return seq_ok && finite ? hal::Status::kOk : hal::Status::kRejected;
}

std::vector<std::string> FriClient::fault_lines() const {
  std::vector<std::string> lines;
  char buf[320];
  if (fault_latched(ClientFault::kPeriodMismatch)) {
    const double configured_ms = hal::to_millis(period_ns_);
    if (reported_multiplier_ != 1) {
      std::snprintf(
          buf, sizeof buf,
          "fri: the controller uses receive multiplier %u (a robot period of %u x %u ms), "
          "which this client does not support: commanding refused, the client answers nothing",
          reported_multiplier_, reported_multiplier_, reported_period_ms_);
      lines.emplace_back(buf);
    } else {
      char measured[160] = "";
      if (measured_period_ns_ > 0 || stamped_period_ns_ > 0) {
        std::snprintf(measured, sizeof measured,
                      ", %.2f ms measured between its messages' arrivals (median), %.2f ms between "
                      "its stamps (lower quartile)",
                      hal::to_millis(measured_period_ns_), hal::to_millis(stamped_period_ns_));
      }
      std::snprintf(
          buf, sizeof buf,
          "fri: send period mismatch: the controller's is %u ms (its sendPeriod field)%s, the "
          "configured one (fri.send_period_s) is %.0f ms: commanding refused, the client "
          "answers nothing",
          reported_period_ms_, measured, configured_ms);
      lines.emplace_back(buf);
    }
  }
  if (fault_latched(ClientFault::kImplausibleState) && implausible_joint_ >= 0) {
    const auto j = static_cast<std::size_t>(implausible_joint_);
    std::snprintf(
        buf, sizeof buf,
        "fri: the controller reported an implausible %s position on A%d: %.6f rad (limits "
        "%.4f..%.4f, change %.6f rad): never commanded back, the client answers nothing",
        implausible_ipo_ ? "interpolator" : "measured", implausible_joint_ + 1, implausible_value_,
        params_.q_min_rad[j], params_.q_max_rad[j], implausible_change_);
    lines.emplace_back(buf);
  }
  return lines;
}

}  // namespace juggler::fri
