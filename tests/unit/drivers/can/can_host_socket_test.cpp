// What the CAN source and publisher do on a kernel the checks can see without AF_CAN (this
// machine's): an interface that does not exist, or is not a CAN interface, fails configure with
// the one line the operator reads. The rest of the socket path runs in the VM (tests/vm/).
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "juggler/can/ball_publisher.hpp"
#include "juggler/can/ball_source.hpp"

namespace juggler::can {
namespace {

class Clock final : public hal::Clock {
 public:
  [[nodiscard]] hal::Nanos now() const noexcept override { return monotonic_ns(); }
};

std::string configure_error(const std::string& interface) {
  Clock clock;
  CanParams p;
  p.interface = interface;
  CanBallSource src(p, clock);
  try {
    src.configure();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(src.poll(std::span<hal::BallObservation>()), -1);  // nothing opened: poll fails
    return e.what();
  }
  return "";
}

TEST(CanBallSourceHost, AMissingInterfaceFailsConfigureWithOneLine) {
  EXPECT_EQ(configure_error("nocan7"), "nocan7: no such interface");
}

TEST(CanBallSourceHost, ANonCanInterfaceFailsConfigureWithOneLine) {
  EXPECT_EQ(configure_error("lo"), "lo: not a CAN interface");
}

TEST(CanBallPublisherHost, FailsConfigureTheSameWayAndCountsUnsentSamples) {
  CanPublisherParams p;
  p.interface = "nocan7";
  CanBallPublisher pub(p);
  try {
    pub.configure();
    FAIL() << "configure succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "nocan7: no such interface");
  }
  EXPECT_FALSE(pub.publish(TrackerSample{}));
  EXPECT_EQ(pub.failed(), 1u);
}

TEST(CanBallSourceHost, RejectsBadParametersAtConstruction) {
  Clock clock;
  CanParams p;
  p.check.tracker_count = 0;
  EXPECT_THROW(CanBallSource(p, clock), std::runtime_error);
}

}  // namespace
}  // namespace juggler::can
