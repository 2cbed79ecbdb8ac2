#pragma once
// Lock-step harness for FriServer against FriClient over loopback UDP: one thread, each period()
// is one send period (server sends, client answers, server polls).
#include <gtest/gtest.h>

#include <functional>
#include <memory>

#include "juggler/fri/fri_client.hpp"
#include "juggler/fri/fri_server.hpp"
#include "juggler/platform/monotonic_clock.hpp"
#include "scripted_controller.hpp"

namespace juggler::fri::testing {

inline FriServerParams server_params(std::uint32_t period_ms) {
  FriServerParams p;
  p.local_address = "127.0.0.1";
  p.local_port = 0;
  p.client_address = "127.0.0.1";
  p.client_port = 0;  // the client's ephemeral port: filter on the address only
  p.send_period_s = period_ms * 1e-3;
  const double lim[7] = {170, 120, 170, 120, 170, 120, 175};
  const double vel[7] = {98, 98, 100, 130, 140, 180, 180};
  for (std::size_t i = 0; i < 7; ++i) {
    p.q_min_rad[i] = -lim[i] * kDeg;
    p.q_max_rad[i] = lim[i] * kDeg;
    p.qd_max_rad_s[i] = vel[i] * kDeg;
    p.qdd_max_rad_s2[i] = 10.0;
  }
  return p;
}

inline FriClientParams client_params(std::uint16_t server_port, std::uint32_t period_ms) {
  // The server's check is what these tests are about: the client's own wire monitor gets limits
  // no test command reaches, so what a test sends is what the server judges.
  FriClientParams p = loopback_client_params(server_port, period_ms * 1e-3);
  p.check_arrival_period = false;  // lock-step periods are not paced in real time
  return p;
}

/// Lock-step harness: each period() is one send period of the robot.
class LockStep : public ::testing::Test {
 protected:
  void SetUp() override {
    // Both bind ephemeral ports: the server opens first, the client is configured with its port,
    // and the server is then told the client's.
    FriServerParams p = server_params(2);
    // Lock-step periods are not paced in real time, so the wall-clock answer latency against the
    // nominal 2 ms period means nothing here (under TSan on a loaded machine its p90 exceeds the
    // 0.3-period jitter bound): only misses and silence decide quality in these tests.
    p.quality.good_latency = 10.0;
    p.quality.good_jitter = 10.0;
    server = std::make_unique<FriServer>(p, clock);
    server->open(kHome);
    client = std::make_unique<FriClient>(client_params(server->local_endpoint().port, 2), clock);
    client->configure();
    client->activate();
    server->set_client_port(client->local_endpoint().port);
  }

  /// One robot period. `answer` false: the client does not answer this one.
  /// Returns the state the client delivered (session as the client reports it).
  hal::ArmState period(const std::function<Joints(const hal::ArmState&)>& loop,
                       bool answer = true) {
    server->poll_answers();
    RobotSnapshot snap;
    snap.q = server->commanded_position();  // a perfect servo
    snap.stamp_ns = static_cast<hal::Nanos>(++ticks) * 2'000'000;
    EXPECT_EQ(server->send_monitor(snap), hal::Status::kOk);
    hal::ArmState s{};
    EXPECT_EQ(client->await_state(s, clock.now() + hal::kNanosPerSecond), hal::Status::kOk);
    if (answer) {
      const Joints q = loop ? loop(s) : Joints{};
      hal::ArmCommand cmd{s.seq, loop ? to_vec(q) : s.q_commanded_rad};
      (void)client->send(cmd);
    }
    server->poll_answers();
    return s;
  }
  /// Runs periods until the server reaches `target` (at most `max` periods); returns how many.
  int run_until(Session target, int max,
                const std::function<Joints(const hal::ArmState&)>& loop = nullptr) {
    for (int k = 1; k <= max; ++k) {
      period(loop);
      if (server->session() == target) return k;
    }
    return -1;
  }

  platform::MonotonicClock clock;
  std::unique_ptr<FriServer> server;
  std::unique_ptr<FriClient> client;
  int ticks = 0;
};

}  // namespace juggler::fri::testing
