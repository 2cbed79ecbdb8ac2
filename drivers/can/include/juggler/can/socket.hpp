#pragma once
// A non-blocking SocketCAN CAN_RAW socket bound to one interface: the transport under the CAN
// ball source and publisher. open/close allocate nothing but may throw std::runtime_error with a
// one-line message; the rest is noexcept, allocation-free, for one thread at a time.
#include <cstdint>
#include <ctime>
#include <span>
#include <string>

#include "juggler/can/codec.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::can {

class CanSocket {
 public:
  CanSocket() = default;
  ~CanSocket();
  CanSocket(const CanSocket&) = delete;
  CanSocket& operator=(const CanSocket&) = delete;

  struct Options {
    /// Receive filters: exactly these 11-bit ids (data frames only). Empty with `filter` set:
    /// receive no data frame at all (a sender-only socket).
    std::span<const std::uint32_t> ids;
    bool filter = true;         ///< false: every data frame on the bus
    bool error_frames = false;  ///< CAN_RAW_ERR_FILTER with every error class
  };

  /// Checks the interface and opens the socket. Throws std::runtime_error, exactly:
  /// `IF: no such interface`, `IF: not a CAN interface`, `IF: is down`, or
  /// `IF: socket(AF_CAN, CAN_RAW): <reason>` (a kernel without SocketCAN: docs/can.md).
  void open(const std::string& interface, const Options& options);
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  [[nodiscard]] int fd() const noexcept { return fd_; }

  enum class Io : std::uint8_t { kOk, kWouldBlock, kError };
  /// Reads one frame if one is waiting. `kernel_stamp` gets the kernel's CLOCK_REALTIME receive
  /// stamp (zero if none came), `realtime_now` CLOCK_REALTIME read right after recvmsg (the
  /// caller reads its own clock next), `dropped` the kernel's count of frames this socket
  /// lost to a full receive buffer (SO_RXQ_OVFL; total since open). kError: see last_errno()
  /// (ENETDOWN: the interface went down).
  [[nodiscard]] Io read(Frame& frame, timespec& kernel_stamp, timespec& realtime_now,
                        std::uint32_t& dropped) noexcept;
  /// Queues one frame. kWouldBlock when the interface's queue is full (ENOBUFS).
  [[nodiscard]] Io write(const Frame& frame) noexcept;
  /// Blocks until a frame is readable or `timeout_ns` passed; true when readable. Not for the loop.
  [[nodiscard]] bool wait_readable(hal::Nanos timeout_ns) noexcept;
  [[nodiscard]] int last_errno() const noexcept { return errno_; }

 private:
  int fd_ = -1;
  int errno_ = 0;
};

/// CLOCK_MONOTONIC (ns): the HAL clock of hil and lab.
[[nodiscard]] hal::Nanos monotonic_ns() noexcept;

}  // namespace juggler::can
