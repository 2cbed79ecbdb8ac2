#include "juggler/fri/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace juggler::fri {

Endpoint make_endpoint(const std::string& address, std::uint16_t port) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) != 1) {
    throw std::invalid_argument("not an IPv4 address: '" + address + "'");
  }
  return Endpoint{a.s_addr, port};
}

UdpSocket::~UdpSocket() { close(); }

void UdpSocket::open(const Endpoint& local) {
  close();
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("UDP socket: ") + std::strerror(errno));
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = local.address_be;
  sa.sin_port = htons(local.port);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&sa), sizeof sa) != 0) {
    const int err = errno;
    ::close(fd);
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &sa.sin_addr, text, sizeof text);
    throw std::runtime_error("UDP bind " + std::string(text) + ":" + std::to_string(local.port) +
                             ": " + std::strerror(err));
  }
  socklen_t len = sizeof sa;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  local_ = Endpoint{sa.sin_addr.s_addr, ntohs(sa.sin_port)};
  fd_ = fd;
}

void UdpSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

UdpSocket::Io UdpSocket::receive(std::span<std::uint8_t> buf, std::size_t& size, Endpoint& from,
                                 bool& truncated) noexcept {
  sockaddr_in sa{};
  socklen_t len = sizeof sa;
  // MSG_TRUNC: the return value is the datagram's real length, so oversize is detected.
  const ssize_t n = ::recvfrom(fd_, buf.data(), buf.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&sa), &len);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Io::kWouldBlock;
    // ECONNREFUSED: an ICMP port-unreachable for an earlier send; not a receive fault.
    if (errno == ECONNREFUSED) return Io::kWouldBlock;
    return Io::kError;
  }
  truncated = static_cast<std::size_t>(n) > buf.size();
  size = truncated ? buf.size() : static_cast<std::size_t>(n);
  from = Endpoint{sa.sin_addr.s_addr, ntohs(sa.sin_port)};
  return Io::kOk;
}

UdpSocket::Io UdpSocket::send_to(std::span<const std::uint8_t> bytes, const Endpoint& to) noexcept {
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_addr.s_addr = to.address_be;
  sa.sin_port = htons(to.port);
  const ssize_t n = ::sendto(fd_, bytes.data(), bytes.size(), 0,
                             reinterpret_cast<const sockaddr*>(&sa), sizeof sa);
  if (n < 0) return (errno == EAGAIN || errno == EWOULDBLOCK) ? Io::kWouldBlock : Io::kError;
  return static_cast<std::size_t>(n) == bytes.size() ? Io::kOk : Io::kError;
}

bool UdpSocket::wait_readable(hal::Nanos timeout_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{};
  if (timeout_ns > 0) {
    ts.tv_sec = static_cast<time_t>(timeout_ns / hal::kNanosPerSecond);
    ts.tv_nsec = static_cast<long>(timeout_ns % hal::kNanosPerSecond);
  }
  const int r = ::ppoll(&p, 1, &ts, nullptr);
  return r > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace juggler::fri
