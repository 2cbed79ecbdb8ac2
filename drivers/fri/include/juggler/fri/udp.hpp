#pragma once
// A non-blocking IPv4 UDP socket, the transport under the FRI client and server.
// open/close may throw std::runtime_error; the rest is noexcept, allocation-free, one thread.
#include <netinet/in.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "juggler/hal/receive_age.hpp"
#include "juggler/hal/types.hpp"

namespace juggler::fri {

/// An IPv4 endpoint in network form.
struct Endpoint {
  std::uint32_t address_be = 0;  ///< network byte order; 0 = any
  std::uint16_t port = 0;        ///< host byte order; 0 = any (as a filter) / ephemeral (to bind)
  [[nodiscard]] bool operator==(const Endpoint&) const = default;
};
/// Parses a dotted IPv4 address ("127.0.0.1", "0.0.0.0"). Throws std::invalid_argument.
[[nodiscard]] Endpoint make_endpoint(const std::string& address, std::uint16_t port);
/// "address:port" ("127.0.0.1:30200"), for the operator's lines.
[[nodiscard]] std::string to_string(const Endpoint& e);

class UdpSocket {
 public:
  UdpSocket() = default;
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Creates the socket and binds it to `local` (port 0: the kernel picks one). Throws on failure.
  void open(const Endpoint& local);
  void close() noexcept;
  [[nodiscard]] bool is_open() const noexcept { return fd_ >= 0; }
  /// The bound local endpoint (after open; the chosen port when bound to 0).
  [[nodiscard]] Endpoint local() const noexcept { return local_; }

  enum class Io : std::uint8_t { kOk, kWouldBlock, kError };
  /// Reads one datagram if one is waiting. `size` gets its length; a datagram longer than `buf`
  /// is reported with `truncated` set (its length clipped to buf.size()). `age_ns` gets how long
  /// ago the kernel received it (from its SO_TIMESTAMPNS stamp, as an age against CLOCK_REALTIME
  /// read right after recvmsg: hal/receive_age.hpp), so a caller that polls once per period
  /// still learns the arrival time: arrival = clock.now() - age_ns. 0 if the datagram has no
  /// stamp, or if its age is negative or above max_stamp_age() (a realtime clock step; then
  /// counted in discarded_stamps()).
  [[nodiscard]] Io receive(std::span<std::uint8_t> buf, std::size_t& size, Endpoint& from,
                           bool& truncated, hal::Nanos& age_ns) noexcept;
  /// Reads and drops every datagram waiting; returns how many.
  std::size_t discard_pending() noexcept;
  /// Sends one datagram.
  [[nodiscard]] Io send_to(std::span<const std::uint8_t> bytes, const Endpoint& to) noexcept;
  /// Waits until a datagram is readable or `timeout_ns` passed (<= 0: just checks).
  /// Returns true when readable.
  [[nodiscard]] bool wait_readable(hal::Nanos timeout_ns) noexcept;

  /// The largest kernel-stamp age receive() believes (ns); default 1 s. A caller bounds it to a
  /// few of its periods (the FRI client: a few send periods). Not reset by open().
  void set_max_stamp_age(hal::Nanos max_age_ns) noexcept { stamp_age_.set_max_age(max_age_ns); }
  [[nodiscard]] hal::Nanos max_stamp_age() const noexcept { return stamp_age_.max_age(); }
  /// Kernel stamps receive() discarded (age negative or above the bound), since construction.
  [[nodiscard]] std::uint64_t discarded_stamps() const noexcept { return stamp_age_.discarded(); }

 private:
  int fd_ = -1;
  Endpoint local_{};
  hal::KernelStampAge stamp_age_{};
};

}  // namespace juggler::fri
