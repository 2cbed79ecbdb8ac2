#include "juggler/can/socket.hpp"

#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace juggler::can {

static_assert(kEffFlag == CAN_EFF_FLAG && kRtrFlag == CAN_RTR_FLAG && kErrFlag == CAN_ERR_FLAG);
static_assert(kSffMask == CAN_SFF_MASK);

namespace {

[[noreturn]] void fail(const std::string& interface, const std::string& what) {
  throw std::runtime_error(interface + ": " + what);
}

// The interface's state through an ordinary socket, so that the messages are the same on a
// kernel without AF_CAN.
void check_interface(const std::string& interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ ||
      ::if_nametoindex(interface.c_str()) == 0) {
    fail(interface, "no such interface");
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) fail(interface, std::string("socket: ") + std::strerror(errno));
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size());
  const bool have_hw = ::ioctl(fd, SIOCGIFHWADDR, &ifr) == 0;
  const unsigned short family = ifr.ifr_hwaddr.sa_family;
  ifr = ifreq{};
  std::memcpy(ifr.ifr_name, interface.c_str(), interface.size());
  const bool have_flags = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  const int err = errno;
  ::close(fd);
  if (have_hw && family != ARPHRD_CAN) fail(interface, "not a CAN interface");
  if (!have_flags) fail(interface, std::string("SIOCGIFFLAGS: ") + std::strerror(err));
  if ((ifr.ifr_flags & IFF_UP) == 0) fail(interface, "is down");
}

}  // namespace

hal::Nanos monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::Nanos>(ts.tv_sec) * hal::kNanosPerSecond + ts.tv_nsec;
}

CanSocket::~CanSocket() { close(); }

void CanSocket::open(const std::string& interface, const Options& o) {
  close();
  check_interface(interface);
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) fail(interface, std::string("socket(AF_CAN, CAN_RAW): ") + std::strerror(errno));
  auto option = [&](int level, int name, const void* value, socklen_t size, const char* what) {
    if (::setsockopt(fd, level, name, value, size) != 0) {
      const int err = errno;
      ::close(fd);
      fail(interface, std::string("setsockopt ") + what + ": " + std::strerror(err));
    }
  };
  if (o.filter) {
    std::array<can_filter, 2 * 16> filters{};
    std::size_t n = 0;
    for (std::uint32_t id : o.ids) {
      if (n == filters.size()) break;
      filters[n++] = can_filter{id & CAN_SFF_MASK, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG};
    }
    // Zero filters: the socket receives no data frame (a sender, or error frames only).
    option(SOL_CAN_RAW, CAN_RAW_FILTER, n > 0 ? filters.data() : nullptr,
           static_cast<socklen_t>(n * sizeof(can_filter)), "CAN_RAW_FILTER");
  }
  const can_err_mask_t err_mask = o.error_frames ? CAN_ERR_MASK : 0;
  option(SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask, "CAN_RAW_ERR_FILTER");
  const int on = 1;
  option(SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on, "SO_TIMESTAMPNS");
  option(SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on, "SO_RXQ_OVFL");
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const int err = errno;
    ::close(fd);
    fail(interface, std::string("bind: ") + std::strerror(err));
  }
  fd_ = fd;
}

void CanSocket::close() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

CanSocket::Io CanSocket::read(Frame& frame, timespec& kernel_stamp, timespec& realtime_now,
                              std::uint32_t& dropped) noexcept {
  can_frame cf{};
  iovec iov{&cf, sizeof cf};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof control;
  const ssize_t n = ::recvmsg(fd_, &msg, 0);
  if (n < 0) {
    errno_ = errno;
    if (errno_ == EAGAIN || errno_ == EWOULDBLOCK || errno_ == EINTR) return Io::kWouldBlock;
    return Io::kError;
  }
  clock_gettime(CLOCK_REALTIME, &realtime_now);
  kernel_stamp = timespec{};
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS)
      std::memcpy(&kernel_stamp, CMSG_DATA(c), sizeof kernel_stamp);
    if (c->cmsg_type == SO_RXQ_OVFL) std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
  }
  if (static_cast<std::size_t>(n) != sizeof cf) {  // not a classic frame (FD frames are off)
    frame = Frame{};
    frame.dlc = 0xFF;
    return Io::kOk;
  }
  frame.id = cf.can_id;
  frame.dlc = cf.len;
  std::memcpy(frame.data.data(), cf.data, 8);
  return Io::kOk;
}

CanSocket::Io CanSocket::write(const Frame& frame) noexcept {
  can_frame cf{};
  cf.can_id = frame.id;
  cf.len = frame.dlc > 8 ? 8 : frame.dlc;
  std::memcpy(cf.data, frame.data.data(), 8);
  const ssize_t n = ::write(fd_, &cf, sizeof cf);
  if (n == static_cast<ssize_t>(sizeof cf)) return Io::kOk;
  errno_ = n < 0 ? errno : EIO;
  return errno_ == ENOBUFS || errno_ == EAGAIN ? Io::kWouldBlock : Io::kError;
}

bool CanSocket::wait_readable(hal::Nanos timeout_ns) noexcept {
  pollfd p{fd_, POLLIN, 0};
  timespec ts{};
  if (timeout_ns > 0) {
    ts.tv_sec = static_cast<time_t>(timeout_ns / hal::kNanosPerSecond);
    ts.tv_nsec = static_cast<long>(timeout_ns % hal::kNanosPerSecond);
  }
  return ::ppoll(&p, 1, &ts, nullptr) > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace juggler::can
