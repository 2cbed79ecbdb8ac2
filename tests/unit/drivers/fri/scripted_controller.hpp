#pragma once
// A scripted FRI controller over real UDP on loopback, after libfranka's MockServer: a test
// queues steps (a monitoring message, what the control loop answers, a check on the datagram the
// client sends back), runs them against a real FriClient, and fails on unconsumed steps or on
// stray datagrams.
#include <gtest/gtest.h>

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/udp.hpp"
#include "juggler/platform/monotonic_clock.hpp"

namespace juggler::fri::testing {

/// Real time plus jumps: timeouts still end, and a test can move time on by seconds at once.
class JumpClock final : public hal::Clock {
 public:
  hal::Nanos now() const noexcept override { return steady_.now() + jump_ns_; }
  void jump(double seconds) noexcept { jump_ns_ += hal::to_nanos(seconds); }

 private:
  platform::MonotonicClock steady_;
  hal::Nanos jump_ns_ = 0;
};

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// A client on an ephemeral loopback port sending to `controller_port` every `send_period_s`,
/// with the iiwa 7's position limits. Rules not under test get values no scheduling hiccup
/// reaches (their own tests set them): no start-up guard, commands expire after 10 s, and wire
/// limits no scripted robot reaches (it jumps 0.01 rad per message).
inline FriClientParams loopback_client_params(std::uint16_t controller_port, double send_period_s) {
  FriClientParams p;
  p.local_address = "127.0.0.1";
  p.local_port = 0;
  p.controller_address = "127.0.0.1";
  p.controller_port = controller_port;
  p.send_period_s = send_period_s;
  p.startup_guard_s = 0.0;
  p.command_expiry_s = 10.0;
  p.connect_timeout_s = 0.0;  // the scripted peer sends only after activate()
  const double lim[7] = {170, 120, 170, 120, 170, 120, 175};
  for (std::size_t i = 0; i < 7; ++i) {
    p.q_min_rad[i] = -lim[i] * kDeg;
    p.q_max_rad[i] = lim[i] * kDeg;
    p.qd_max_rad_s[i] = 1e3;
    p.qdd_max_rad_s2[i] = 1e7;
  }
  return p;
}

inline const Joints kHome = {0.0, 1.0472, 0.0, -1.5708, 0.0, -1.0472, 0.0};

/// A complete monitoring message as a Sunrise controller sends it.
inline MonitorMsg make_monitor(std::uint32_t seq, Session session,
                               Quality quality = Quality::kExcellent, const Joints& ipo = kHome) {
  MonitorMsg m;
  m.seq = seq;
  m.reflected_seq = seq == 0 ? 0 : seq - 1;
  m.has_robot_info = true;
  m.has_safety = true;
  m.n_drive_states = 7;
  for (auto& d : m.drive_state) d = DriveState::kActive;
  m.has_operation_mode = true;
  m.operation_mode = OperationMode::kAutomatic;
  m.session = session;
  m.quality = quality;
  m.has_send_period = true;
  m.send_period_ms = 5;
  m.has_receive_multiplier = true;
  m.receive_multiplier = 1;
  m.q_measured = ipo;
  m.has_tau_measured = m.has_tau_external = true;
  m.has_q_commanded = true;
  m.q_commanded = ipo;
  const hal::Nanos t = 1'000'000'000 + static_cast<hal::Nanos>(seq) * 5'000'000;
  m.has_stamp = true;
  m.stamp_sec = static_cast<std::uint32_t>(t / hal::kNanosPerSecond);
  m.stamp_nanosec = static_cast<std::uint32_t>(t % hal::kNanosPerSecond);
  m.has_ipo = m.has_ipo_q = true;
  m.ipo_q = ipo;
  m.has_client_command_mode = true;
  m.client_command_mode = ClientCommandMode::kPosition;
  m.has_overlay_type = true;
  m.overlay_type = OverlayType::kJoint;
  return m;
}

inline hal::Vec7 to_vec(const Joints& j) {
  hal::Vec7 v;
  for (int i = 0; i < 7; ++i) v.v[i] = j[static_cast<std::size_t>(i)];
  return v;
}

inline Joints offset(const Joints& j, double d) {
  Joints o = j;
  for (auto& x : o) x += d;
  return o;
}

class ScriptedController {
 public:
  using Loop = std::function<hal::ArmCommand(const hal::ArmState&)>;
  using Check = std::function<void(const CommandMsg&)>;

  ScriptedController() { socket_.open(make_endpoint("127.0.0.1", 0)); }
  ~ScriptedController() {
    EXPECT_TRUE(steps_.empty()) << steps_.size()
                                << " unconsumed step(s), first: " << steps_.front().what;
    EXPECT_FALSE(receive(0).has_value()) << "the client sent a datagram no step expected";
  }

  [[nodiscard]] std::uint16_t port() const { return socket_.local().port; }
  void connect(std::uint16_t client_port) { client_ = make_endpoint("127.0.0.1", client_port); }

  /// Next step: send `msg`; the loop answers the state the client delivers; `check` the answer.
  ScriptedController& expect(std::string what, const MonitorMsg& msg, Loop loop, Check check) {
    steps_.push_back({std::move(what), msg, std::move(loop), std::move(check), true});
    return *this;
  }
  /// Next step: send `msg`; the client must answer nothing.
  ScriptedController& expect_silence(std::string what, const MonitorMsg& msg, Loop loop) {
    steps_.push_back({std::move(what), msg, std::move(loop), nullptr, false});
    return *this;
  }

  /// Runs every queued step against `client`.
  void run(FriClient& client, const hal::Clock& clock) {
    while (!steps_.empty()) {
      Step step = std::move(steps_.front());
      steps_.pop_front();
      SCOPED_TRACE(step.what);
      send(step.msg);
      hal::ArmState state{};
      const hal::Status got = client.await_state(state, clock.now() + 2 * hal::kNanosPerSecond);
      ASSERT_EQ(got, hal::Status::kOk) << "client delivered no state";
      EXPECT_EQ(state.seq, step.msg.seq);
      last_state = state;
      const hal::ArmCommand cmd =
          step.loop ? step.loop(state) : hal::ArmCommand{state.seq, state.q_commanded_rad};
      last_send = client.send(cmd);
      if (step.expect_answer) {
        const auto answer = receive(2 * hal::kNanosPerSecond);
        ASSERT_TRUE(answer.has_value()) << "no answer";
        EXPECT_EQ(answer->reflected_seq, step.msg.seq);
        if (step.check) step.check(*answer);
      } else {
        EXPECT_FALSE(receive(20'000'000).has_value()) << "unexpected answer";
      }
    }
  }

  void send(const MonitorMsg& m) {
    std::array<std::uint8_t, kMaxDatagramBytes> buf{};
    const EncodeResult r = encode_monitor(m, buf);
    ASSERT_EQ(r.status, EncodeStatus::kOk);
    send_bytes(std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(r.size)));
  }
  void send_bytes(const std::vector<std::uint8_t>& b) {
    ASSERT_EQ(socket_.send_to(b, client_), UdpSocket::Io::kOk);
  }
  std::vector<std::uint8_t> bytes_of(const MonitorMsg& m) {
    std::array<std::uint8_t, kMaxDatagramBytes> buf{};
    const EncodeResult r = encode_monitor(m, buf);
    return {buf.begin(), buf.begin() + static_cast<long>(r.size)};
  }

  /// The client's next answer within `timeout_ns` of real time.
  std::optional<CommandMsg> receive(hal::Nanos timeout_ns) {
    std::array<std::uint8_t, kMaxDatagramBytes + 1> buf{};
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = false;
    hal::Nanos age_ns = 0;
    if (timeout_ns > 0) (void)socket_.wait_readable(timeout_ns);
    if (socket_.receive(buf, size, from, truncated, age_ns) != UdpSocket::Io::kOk)
      return std::nullopt;
    CommandMsg c;
    const Reject r = decode_command(std::span<const std::uint8_t>(buf.data(), size), c);
    EXPECT_EQ(r, Reject::kNone) << to_string(r);
    return c;
  }

  hal::ArmState last_state{};
  hal::Status last_send = hal::Status::kOk;

 private:
  struct Step {
    std::string what;
    MonitorMsg msg;
    Loop loop;
    Check check;
    bool expect_answer;
  };
  UdpSocket socket_;
  Endpoint client_{};
  std::deque<Step> steps_;
};

}  // namespace juggler::fri::testing
