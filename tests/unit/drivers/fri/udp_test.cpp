// UdpSocket's kernel receive stamps over real loopback UDP: the age of a datagram that waited in
// the socket, and a stamp older than the caller's bound discarded and counted.
#include "juggler/fri/udp.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <thread>

namespace juggler::fri {
namespace {

constexpr hal::Nanos kMs = 1'000'000;

struct Loopback {
  Loopback() {
    rx.open(make_endpoint("127.0.0.1", 0));
    tx.open(make_endpoint("127.0.0.1", 0));
    // Linux turns receive stamping on lazily (deferred work) when the machine's first socket
    // asks for it; until then a datagram is stamped when it is read, age ~0. Wait until a
    // datagram that waited 2 ms shows it.
    for (int i = 0; i < 500 && send_wait_receive(2) < 2 * kMs; ++i) {
    }
  }
  // Sends one datagram, lets it wait `wait_ms` in the receiving socket, then reads it.
  hal::Nanos send_wait_receive(int wait_ms) {
    const std::array<std::uint8_t, 4> bytes{1, 2, 3, 4};
    EXPECT_EQ(tx.send_to(bytes, rx.local()), UdpSocket::Io::kOk);
    EXPECT_TRUE(rx.wait_readable(kMs * 1000));
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
    std::array<std::uint8_t, 16> buf{};
    std::size_t size = 0;
    Endpoint from{};
    bool truncated = true;
    hal::Nanos age = -1;
    EXPECT_EQ(rx.receive(buf, size, from, truncated, age), UdpSocket::Io::kOk);
    EXPECT_EQ(size, 4u);
    EXPECT_FALSE(truncated);
    EXPECT_EQ(from, tx.local());
    return age;
  }
  UdpSocket rx, tx;
};

TEST(UdpSocket, ReportsHowLongADatagramWaitedFromTheKernelStamp) {
  Loopback link;
  EXPECT_EQ(link.rx.max_stamp_age(), hal::kNanosPerSecond);  // the default bound
  const hal::Nanos age = link.send_wait_receive(20);
  EXPECT_GE(age, 20 * kMs);  // it arrived before the 20 ms wait began
  EXPECT_EQ(link.rx.discarded_stamps(), 0u);
}

TEST(UdpSocket, DiscardsAndCountsAStampOlderThanTheBound) {
  Loopback link;
  link.rx.set_max_stamp_age(5 * kMs);        // a caller's few periods
  EXPECT_EQ(link.send_wait_receive(20), 0);  // 20 ms > 5 ms: taken as received now
  EXPECT_EQ(link.rx.discarded_stamps(), 1u);
  link.rx.set_max_stamp_age(hal::kNanosPerSecond);
  EXPECT_GE(link.send_wait_receive(20), 20 * kMs);
  EXPECT_EQ(link.rx.discarded_stamps(), 1u);
}

}  // namespace
}  // namespace juggler::fri
