#pragma once
// The ball tracker over SocketCAN: the HAL ball source of `hil` and `lab` with
// `ball_transport: can` (docs/can.md). No thread: CAN_RAW is non-blocking and drained in poll().
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "juggler/can/assembler.hpp"
#include "juggler/can/error_frames.hpp"
#include "juggler/can/params.hpp"
#include "juggler/can/socket.hpp"
#include "juggler/hal/interfaces.hpp"
#include "juggler/hal/latency_histogram.hpp"

namespace juggler::can {

/// The source's own counters, beside the assembler's verdicts.
struct SourceCounters {
  std::array<std::uint64_t, kCanFaultCount> faults{};  ///< error frames by fault (one frame may
                                                       ///< report several)
  std::uint64_t error_frames = 0;                      ///< error frames received
  std::uint64_t kernel_dropped = 0;  ///< frames the kernel dropped for a full receive buffer
  std::uint64_t read_errors = 0;     ///< recvmsg failures (ENETDOWN: the interface went down)
  int last_errno = 0;
  hal::LatencyHistogram age_at_poll;  ///< HAL time at poll minus capture, accepted samples
  [[nodiscard]] std::uint64_t fault(CanFault f) const noexcept {
    return faults[static_cast<std::size_t>(f)];
  }
};

/// The counts the run summary reports (`can_*`), as `f(name, count)`; not for the loop (names are
/// built).
template <class F>
void for_each_field(const SourceCounters& c, F&& f) {
  for (std::size_t k = 0; k < kCanFaultCount; ++k) {
    f(std::string("fault_") + to_string(static_cast<CanFault>(k)), c.faults[k]);
  }
  hal::named_fields<"error_frames kernel_dropped read_errors">(f, c.error_frames, c.kernel_dropped,
                                                               c.read_errors);
}

/// Reads the configured trackers' frames from a CAN_RAW socket (kernel filters for their ids
/// only), reassembles and checks each sample (assembler.hpp) and hands the accepted ones to the
/// loop, capture stamps on the HAL clock: the kernel's receive time of the sample's BallPos frame
/// (the SO_TIMESTAMPNS receive age against CLOCK_REALTIME read right after recvmsg, put on the HAL
/// clock by one HAL - realtime offset read per poll) minus the age the tracker sent.
class CanBallSource final : public hal::BallSource {
 public:
  /// Frames read per poll at most (the rest stays queued in the socket for the next poll).
  static constexpr std::size_t kMaxFramesPerPoll = 64;
  /// A kernel receive age outside [0, this] is a bad stamp (realtime clock stepped).
  static constexpr hal::Nanos kMaxReceiveAgeNs = hal::kNanosPerSecond;

  /// `clock` is the HAL clock (CLOCK_MONOTONIC in hil and lab); it must outlive this object.
  CanBallSource(const CanParams& params, const hal::Clock& clock);

  /// Opens the socket. Main thread only. Throws std::runtime_error with one line naming the
  /// interface: `IF: no such interface`, `IF: is down`, `IF: not a CAN interface`, ...
  void configure() override;
  /// Starts the silent-tracker clock. Main thread only.
  void activate() override;
  /// Closes the socket. Main thread only.
  void deactivate() override;

  /// Drains what arrived (at most kMaxFramesPerPoll frames) without blocking and writes the
  /// accepted samples, oldest capture first, into `out`. Returns how many, or -1 when not
  /// configured, after a read error (the interface went down) or once the controller reported
  /// bus-off (latched). Loop thread only; never blocks, never allocates.
  [[nodiscard]] int poll(std::span<hal::BallObservation> out) noexcept override;
  /// The same, with what the wire said about each sample (tracker id, counter, quality, ages).
  /// For tools and tests; the loop uses poll().
  [[nodiscard]] int poll_samples(std::span<CanSample> out) noexcept;

  /// Blocks until a frame is readable or `timeout_ns` passed. NOT for the loop: tools and tests.
  [[nodiscard]] bool wait(hal::Nanos timeout_ns) noexcept;

  [[nodiscard]] const AssemblerCounters& counters() const noexcept { return assembler_.counters(); }
  [[nodiscard]] const SourceCounters& source_counters() const noexcept { return counters_; }
  [[nodiscard]] const SampleAssembler& assembler() const noexcept { return assembler_; }
  [[nodiscard]] bool bus_off() const noexcept { return bus_off_; }
  [[nodiscard]] const CanParams& params() const noexcept { return params_; }

 private:
  template <class Put>
  int drain(std::size_t room, Put&& put) noexcept;

  CanParams params_;
  const hal::Clock& clock_;
  CanSocket socket_;
  SampleAssembler assembler_;
  SourceCounters counters_{};
  std::array<std::uint32_t, 2 * kMaxTrackers> ids_{};
  std::size_t id_count_ = 0;
  bool started_ = false;
  bool bus_off_ = false;
  bool failed_ = false;
  std::uint32_t dropped_seen_ = 0;
};

}  // namespace juggler::can
