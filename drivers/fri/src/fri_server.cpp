// Robot side of FRI 1.x for the emulator. See fri_server.hpp and drivers/fri/README.md.
#include "juggler/fri/fri_server.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "juggler/fri/send_period.hpp"

namespace juggler::fri {

FriServer::FriServer(FriServerParams params, const hal::Clock& clock)
    : params_(std::move(params)),
      clock_(clock),
      period_ns_(send_period_ns(params_.send_period_s)) {}

void FriServer::open(const Joints& q0) {
  const int n = params_.n_joints;
  if (n < 1 || n > kMaxJoints) throw std::runtime_error("fri server: n_joints out of range");
  if (period_ns_ == 0) {
    throw std::runtime_error(
        "fri server: send_period_s must be a whole number of milliseconds in 1-100 ms, got " +
        std::to_string(params_.send_period_s) + " s");
  }
  const auto& qt = params_.quality;
  if (qt.window < 1 || qt.window > static_cast<int>(window_.size()) || qt.min_samples < 1 ||
      qt.min_samples > qt.window) {
    throw std::runtime_error("fri server: quality window out of range");
  }
  const double period_s = params_.send_period_s;
  auto periods_of = [period_s](double silence_s, const char* what) {
    if (!(silence_s > 0.0 && silence_s <= 10.0)) {
      throw std::runtime_error(std::string("fri server: ") + what + " must be in (0, 10] s");
    }
    return std::max(1, static_cast<int>(std::lround(silence_s / period_s)));
  };
  poor_after_periods_ = periods_of(qt.poor_after_silence_s, "quality.poor_after_silence_s");
  timeout_periods_ = periods_of(params_.answer_timeout_s, "answer_timeout_s");
  for (int i = 0; i < n; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (!(params_.q_min_rad[j] < params_.q_max_rad[j]) || !(params_.qd_max_rad_s[j] > 0) ||
        !(params_.qdd_max_rad_s2[j] > 0)) {
      throw std::runtime_error("fri server: joint " + std::to_string(i + 1) +
                               " needs q_min < q_max and positive velocity/acceleration limits");
    }
  }
  if (!(params_.delta_slack >= 1.0 && params_.delta_slack <= 10.0)) {
    throw std::runtime_error("fri server: delta_slack must be in [1, 10]");
  }
  client_ = make_endpoint(params_.client_address, params_.client_port);
  socket_.open(make_endpoint(params_.local_address, params_.local_port));
  open_ = true;
  session_ = Session::kMonitoringWait;
  quality_ = Quality::kPoor;
  safety_ = Safety::kNormal;
  commanding_enabled_ = params_.auto_start_commanding;
  ipo_q_ = q0;
  ipo_reported_ = q0;
  ipo_before_ = q0;
  have_sent_ = false;
  answered_current_ = false;
  applied_current_ = false;
  peaks_ = {};
  last_stop_ = {};
  window_next_ = window_filled_ = 0;
  periods_without_answer_ = 0;
  stats_ = {};
}

void FriServer::close() noexcept {
  socket_.close();
  open_ = false;
  session_ = Session::kIdle;
}

void FriServer::stop_commanding() noexcept {
  commanding_enabled_ = false;
  if (session_ == Session::kCommandingWait || session_ == Session::kCommandingActive) {
    leave_commanding();
  }
}

void FriServer::leave_commanding() noexcept {
  ++counters_.commanding_left;
  session_ = quality_ >= Quality::kGood ? Session::kMonitoringReady : Session::kMonitoringWait;
  wait_consistent_ = 0;
}

void FriServer::end_period() noexcept {
  const int window = params_.quality.window;
  window_[static_cast<std::size_t>(window_next_)] = Sample{answered_current_, current_latency_};
  window_next_ = (window_next_ + 1) % window;
  if (window_filled_ < window) ++window_filled_;
  if (answered_current_) {
    periods_without_answer_ = 0;
  } else {
    ++counters_.missing;
    ++periods_without_answer_;
  }
  if (session_ == Session::kCommandingActive && !applied_current_) ++counters_.held_periods;
}

void FriServer::update_quality() noexcept {
  const auto& t = params_.quality;
  // Median and 90th percentile rather than mean and deviation: one slow answer (a cold cache, a
  // page fault) must not mark a whole window as jittery.
  int answered = 0;
  for (int i = 0; i < window_filled_; ++i) {
    const Sample& s = window_[static_cast<std::size_t>(i)];
    if (s.answered) scratch_[static_cast<std::size_t>(answered++)] = s.latency;
  }
  stats_.samples = window_filled_;
  stats_.consecutive_misses = periods_without_answer_;
  stats_.miss = window_filled_ > 0
                    ? 1.0 - static_cast<double>(answered) / static_cast<double>(window_filled_)
                    : 1.0;
  stats_.latency = 0.0;
  stats_.jitter = 0.0;
  if (answered > 0) {
    const auto begin = scratch_.begin();
    const auto end = begin + answered;
    const auto mid = begin + answered / 2;
    std::nth_element(begin, mid, end);
    stats_.latency = *mid;
    const auto p90 = begin + (answered * 9) / 10;
    std::nth_element(begin, p90, end);
    stats_.jitter = *p90 - stats_.latency;
    if (stats_.jitter < 0.0) stats_.jitter = 0.0;
  }

  if (window_filled_ < t.min_samples || periods_without_answer_ >= poor_after_periods_) {
    quality_ = Quality::kPoor;
  } else if (stats_.miss <= t.excellent_miss && stats_.latency <= t.excellent_latency &&
             stats_.jitter <= t.excellent_jitter) {
    quality_ = Quality::kExcellent;
  } else if (stats_.miss <= t.good_miss && stats_.latency <= t.good_latency &&
             stats_.jitter <= t.good_jitter) {
    quality_ = Quality::kGood;
  } else if (stats_.miss <= t.fair_miss) {
    quality_ = Quality::kFair;
  } else {
    quality_ = Quality::kPoor;
  }
  quality_ = std::min(quality_, quality_ceiling_);
}

void FriServer::update_session() noexcept {
  const bool good = quality_ >= Quality::kGood;
  // What keeps commanding going once it runs: GOOD, or FAIR as an injected fault.
  const bool keeps = good || (params_.command_at_fair && quality_ == Quality::kFair);
  switch (session_) {
    case Session::kIdle: break;
    case Session::kMonitoringWait:
      if (good) session_ = Session::kMonitoringReady;
      break;
    case Session::kMonitoringReady:
      if (!good) {
        session_ = Session::kMonitoringWait;
      } else if (commanding_enabled_ && safety_ == Safety::kNormal) {
        session_ = Session::kCommandingWait;
        wait_consistent_ = 0;
      }
      break;
    case Session::kCommandingWait:
    case Session::kCommandingActive:
      if (periods_without_answer_ >= timeout_periods_) {
        ++counters_.left_on_timeout;
        leave_commanding();
      } else if (!keeps) {
        ++counters_.left_on_quality;
        leave_commanding();
      } else if (session_ == Session::kCommandingWait &&
                 wait_consistent_ >= params_.commanding_wait_periods) {
        session_ = Session::kCommandingActive;
        ++counters_.commanding_entered;
        // The interpolator is at rest here (it held through COMMANDING_WAIT).
        ipo_reported_ = ipo_q_;
        ipo_before_ = ipo_q_;
      }
      break;
  }
}

hal::Status FriServer::send_monitor(const RobotSnapshot& snap) noexcept {
  if (!open_) return hal::Status::kShutdown;
  if (have_sent_) end_period();
  update_quality();
  update_session();
  // A robot period ends here, whether or not the datagram reaches the client.
  ipo_before_ = ipo_reported_;
  ipo_reported_ = ipo_q_;

  const int n = params_.n_joints;
  const bool commanding = session_ == Session::kCommandingActive;
  MonitorMsg m;
  m.seq = seq_++;
  m.reflected_seq = last_client_seq_;
  m.n_joints = n;
  m.has_robot_info = true;
  m.has_safety = true;
  m.safety = safety_;
  m.has_operation_mode = true;
  m.operation_mode = params_.operation_mode;
  m.n_drive_states = n;
  for (auto& d : m.drive_state) d = DriveState::kActive;
  m.has_control_mode = true;
  m.control_mode = ControlMode::kPosition;
  m.has_connection_info = true;
  m.session = session_;
  m.quality = quality_;
  m.has_send_period = true;
  m.send_period_ms = wire_period_ms(period_ns_);
  m.has_receive_multiplier = true;
  m.receive_multiplier = 1;
  m.has_q_measured = true;
  m.q_measured = snap.q;
  m.has_tau_measured = true;
  m.tau_measured = snap.tau;
  m.has_tau_external = true;
  m.tau_external = snap.tau_external;
  m.has_q_commanded = true;
  m.q_commanded = ipo_q_;
  m.has_tau_commanded = true;
  m.tau_commanded = snap.tau;
  const hal::Nanos stamp = snap.stamp_ns < 0 ? 0 : snap.stamp_ns;
  m.has_stamp = true;
  m.stamp_sec = static_cast<std::uint32_t>(stamp / hal::kNanosPerSecond);
  m.stamp_nanosec = static_cast<std::uint32_t>(stamp % hal::kNanosPerSecond);
  m.has_ipo = true;
  m.has_ipo_q = true;
  m.ipo_q = ipo_q_;
  m.has_client_command_mode = true;
  m.client_command_mode = ClientCommandMode::kPosition;
  m.has_overlay_type = true;
  m.overlay_type = OverlayType::kJoint;
  m.has_tracking_performance = true;
  m.tracking_performance = commanding ? 1.0 : 0.0;

  const auto region = message_region(params_.framing, tx_);
  const EncodeResult enc = encode_monitor(m, region);
  std::size_t size = enc.status == EncodeStatus::kOk ? frame(params_.framing, tx_, enc.size) : 0;
  last_sent_seq_ = m.seq;
  last_sent_ns_ = clock_.now();
  have_sent_ = true;
  answered_current_ = false;
  applied_current_ = false;
  current_latency_ = 0.0;
  if (size == 0) {
    ++counters_.send_errors;
    return hal::Status::kError;
  }
  const std::span<const std::uint8_t> datagram(tx_.data(), size);
  if (tap_ != nullptr && !tap_->outgoing(datagram)) return hal::Status::kOk;
  return send_raw(datagram);
}

hal::Status FriServer::send_raw(std::span<const std::uint8_t> datagram) noexcept {
  if (!open_) return hal::Status::kShutdown;
  if (socket_.send_to(datagram, client_) != UdpSocket::Io::kOk) {
    ++counters_.send_errors;
    return hal::Status::kError;
  }
  ++counters_.sent;
  return hal::Status::kOk;
}

int FriServer::poll_answers() noexcept {
  if (!open_) return 0;
  int valid = 0;
  for (;;) {
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = false;
    hal::Nanos age_ns = 0;
    if (socket_.receive(rx_, size, from, truncated, age_ns) != UdpSocket::Io::kOk) break;
    const hal::Nanos receive_ns = clock_.now() - age_ns;
    if (from.address_be != client_.address_be || (client_.port != 0 && from.port != client_.port)) {
      counters_.rejected.count(Reject::kWrongSource);
      continue;
    }
    if (truncated) {
      counters_.rejected.count(Reject::kTooLong);
      continue;
    }
    const std::span<std::uint8_t> bytes(rx_.data(), size);
    if (tap_ != nullptr && !tap_->incoming(bytes)) continue;
    const auto frame = unframe(params_.framing, bytes);
    if (frame.reject != Reject::kNone) {
      counters_.rejected.count(frame.reject);
      continue;
    }
    CommandMsg c;
    const Reject r = decode_command(frame.message, c, params_.n_joints);
    if (r != Reject::kNone) {
      counters_.rejected.count(r);
      continue;
    }
    ++valid;
    handle_answer(c, receive_ns);
  }
  return valid;
}

AxisDeltaVerdict FriServer::judge_axis_delta(const Joints& q, Joints& v_ratio,
                                             Joints& a_ratio) const noexcept {
  const double T = params_.send_period_s;
  const double slack = params_.delta_slack;
  AxisDeltaVerdict v;
  for (int i = 0; i < params_.n_joints; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (!(q[j] >= params_.q_min_rad[j] - kAxisDeltaPosition_rad &&
          q[j] <= params_.q_max_rad[j] + kAxisDeltaPosition_rad)) {
      if (!v.position) v.position_joint = i + 1;
      v.position = true;
    }
    const double qd = std::abs(q[j] - ipo_reported_[j]) / T;
    const double qdd = std::abs(q[j] - 2.0 * ipo_reported_[j] + ipo_before_[j]) / (T * T);
    v_ratio[j] = qd / params_.qd_max_rad_s[j];
    a_ratio[j] = qdd / params_.qdd_max_rad_s2[j];
    if (v_ratio[j] > v.velocity_ratio) {
      v.velocity_ratio = v_ratio[j];
      v.velocity_joint = i + 1;
    }
    if (a_ratio[j] > v.acceleration_ratio) {
      v.acceleration_ratio = a_ratio[j];
      v.acceleration_joint = i + 1;
    }
    if (qd >
        params_.qd_max_rad_s[j] * slack * (1.0 + kAxisDeltaRelative) + kAxisDeltaVelocity_rad_s) {
      v.velocity = true;
    }
    if (qdd > params_.qdd_max_rad_s2[j] * slack * (1.0 + kAxisDeltaRelative) +
                  kAxisDeltaAcceleration_rad_s2) {
      v.acceleration = true;
    }
  }
  return v;
}

void FriServer::handle_answer(const CommandMsg& c, hal::Nanos receive_ns) noexcept {
  ++counters_.answers;
  last_client_seq_ = c.seq;
  if (!have_sent_) {
    ++counters_.unknown_seq;
    return;
  }
  if (c.reflected_seq != last_sent_seq_) {
    const auto behind = static_cast<std::int32_t>(last_sent_seq_ - c.reflected_seq);
    if (behind > 0 && behind <= params_.quality.window) {
      ++counters_.late;
    } else {
      ++counters_.unknown_seq;
    }
    return;
  }
  if (answered_current_) {
    ++counters_.duplicate;
    return;
  }
  answered_current_ = true;
  ++counters_.on_time;
  const hal::Nanos latency = receive_ns - last_sent_ns_;
  latency_.add(latency);
  current_latency_ = static_cast<double>(latency) / static_cast<double>(period_ns_);

  const int n = params_.n_joints;
  if (session_ == Session::kCommandingWait) {
    bool consistent = c.has_joint_position;
    for (int i = 0; consistent && i < n; ++i) {
      const auto j = static_cast<std::size_t>(i);
      consistent = std::abs(c.q[j] - ipo_q_[j]) <= params_.wait_tolerance_rad;
    }
    if (consistent) {
      ++wait_consistent_;
    } else {
      ++counters_.inconsistent_wait;
      wait_consistent_ = 0;
    }
  } else if (session_ == Session::kCommandingActive) {
    if (!c.has_joint_position) {
      ++counters_.no_position;
      return;
    }
    Joints v_ratio{}, a_ratio{};
    const AxisDeltaVerdict verdict = judge_axis_delta(c.q, v_ratio, a_ratio);
    ++counters_.axis_delta_judged;
    for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
      peaks_.velocity_ratio[j] = std::max(peaks_.velocity_ratio[j], v_ratio[j]);
      peaks_.acceleration_ratio[j] = std::max(peaks_.acceleration_ratio[j], a_ratio[j]);
    }
    if (!verdict.ok()) {
      ++counters_.illegal_axis_delta;
      if (verdict.position) ++counters_.illegal_axis_delta_position;
      if (verdict.velocity) ++counters_.illegal_axis_delta_velocity;
      if (verdict.acceleration) ++counters_.illegal_axis_delta_acceleration;
      last_stop_ = verdict;
      safety_ = Safety::kStopLevel1;
      leave_commanding();
      return;
    }
    ipo_q_ = c.q;
    applied_current_ = true;
  }
}

}  // namespace juggler::fri
