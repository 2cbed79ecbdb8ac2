#include "juggler/fri/udp.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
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

std::string to_string(const Endpoint& e) {
  in_addr a{};
  a.s_addr = e.address_be;
  char text[INET_ADDRSTRLEN] = {};
  inet_ntop(AF_INET, &a, text, sizeof text);
  return std::string(text) + ":" + std::to_string(e.port);
}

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
    throw std::runtime_error("UDP bind " + to_string(local) + ": " + std::strerror(err));
  }
  const int on = 1;
  // Kernel receive stamps (CLOCK_REALTIME) on every datagram; see receive().
  (void)::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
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
                                 bool& truncated, hal::Nanos& age_ns) noexcept {
  sockaddr_in sa{};
  iovec iov{buf.data(), buf.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_name = &sa;
  msg.msg_namelen = sizeof sa;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  // MSG_TRUNC: the return value is the datagram's real length, so oversize is detected.
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_TRUNC);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return Io::kWouldBlock;
    // ECONNREFUSED: an ICMP port-unreachable for an earlier send; not a receive fault.
    if (errno == ECONNREFUSED) return Io::kWouldBlock;
    return Io::kError;
  }
  age_ns = 0;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec stamp{};
      std::memcpy(&stamp, CMSG_DATA(c), sizeof stamp);
      age_ns = stamp_age_.age_of(stamp);
    }
  }
  truncated = static_cast<std::size_t>(n) > buf.size();
  size = truncated ? buf.size() : static_cast<std::size_t>(n);
  from = Endpoint{sa.sin_addr.s_addr, ntohs(sa.sin_port)};
  return Io::kOk;
}

std::size_t UdpSocket::discard_pending() noexcept {
  std::size_t n = 0;
  std::uint8_t sink[1];
  while (::recv(fd_, sink, sizeof sink, MSG_DONTWAIT | MSG_TRUNC) >= 0) ++n;
  return n;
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
