#include "emulator/fri_tap.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace juggler::emu {
namespace {

const LinkFaultParams& in_place_only(const LinkFaultParams& p) {
  if (!LinkImpairment::supports_in_place(p)) {
    throw std::invalid_argument(
        "faults.fri.to_robot: delay, jitter, duplicates and reordering apply to the robot -> "
        "client direction only (faults.fri.to_client)");
  }
  return p;
}

}  // namespace

const char* to_string(JunkKind k) noexcept {
  switch (k) {
    case JunkKind::kWrongSource: return "wrong_source";
    case JunkKind::kTruncated: return "truncated";
    case JunkKind::kOversized: return "oversized";
    case JunkKind::kCorrupted: return "corrupted";
    case JunkKind::kWrongIdentifier: return "wrong_identifier";
  }
  return "?";
}

FriTap::FriTap(const LinkFaultParams& to_client, const LinkFaultParams& to_robot,
               std::uint64_t seed, const hal::Clock& clock, JunkParams junk)
    : to_client_(to_client, seed * 2 + 1),
      to_robot_(in_place_only(to_robot), seed * 2 + 2),
      clock_(clock),
      junk_(junk),
      junk_rng_(seed * 2 + 3) {
  if (!(junk.probability >= 0.0 && junk.probability <= 1.0)) {
    throw std::invalid_argument(
        "faults.fri.to_client.junk_probability: expected a number in [0, 1]");
  }
}

void FriTap::attach(fri::FriServer& server, hal::Nanos start_ns) {
  server_ = &server;
  start_ns_ = start_ns;
  if (junk_.probability > 0.0) {
    fri::Endpoint local = server.local_endpoint();
    local.port = 0;  // the controller's address, another port
    wrong_source_.open(local);
  }
}

void FriTap::send_junk(std::span<const std::uint8_t> genuine) noexcept {
  const auto kind = static_cast<JunkKind>(next_junk_++ % kJunkKinds);
  const std::size_t n = genuine.size() < junk_buf_.size() ? genuine.size() : junk_buf_.size();
  std::copy_n(genuine.begin(), n, junk_buf_.begin());
  std::span<const std::uint8_t> out(junk_buf_.data(), n);
  switch (kind) {
    case JunkKind::kWrongSource: {
      const fri::Endpoint to = server_->client_endpoint();
      if (wrong_source_.send_to(out, to) == fri::UdpSocket::Io::kOk) ++junk_sent_[0];
      return;
    }
    case JunkKind::kTruncated: out = out.first(1 + junk_rng_.below(n > 1 ? n - 1 : 1)); break;
    case JunkKind::kOversized:
      std::fill(junk_buf_.begin() + static_cast<std::ptrdiff_t>(n), junk_buf_.end(), 0);
      out = std::span<const std::uint8_t>(junk_buf_.data(), junk_buf_.size());
      break;
    case JunkKind::kCorrupted: {
      // Random bytes of the message's first 8 (header tags, lengths, identifier, counters)
      // XORed: the structure breaks. A corrupted byte deeper in, inside a double, can leave a
      // well-formed message with a wrong value, which no FRI 1.x receiver can tell (the format
      // has no checksum; on a wire, UDP's checksum guards against it; fri2 framing's CRC-32 would).
      const std::size_t head = fri::frame_header_bytes(server_->framing());
      const std::size_t span = n > head + 8 ? 8 : (n > head ? n - head : 1);
      for (int k = 0; k < 3; ++k) {
        junk_buf_[head + junk_rng_.below(span)] ^=
            static_cast<std::uint8_t>(1 + junk_rng_.below(255));
      }
      break;
    }
    case JunkKind::kWrongIdentifier: {
      // Our encoder writes the header first: 0x0A <len> 0x08 <identifier varint>. Change the
      // varint's low bits (its continuation bit kept), then frame again so nothing else is wrong.
      const fri::Framing f = server_->framing();
      const std::size_t head = fri::frame_header_bytes(f);
      const std::size_t message = n - head - fri::frame_trailer_bytes(f);
      if (message < 4 || junk_buf_[head] != 0x0A || junk_buf_[head + 2] != 0x08) return;
      junk_buf_[head + 3] ^= 0x01;
      const std::size_t size =
          fri::frame(f, std::span<std::uint8_t>(junk_buf_.data(), junk_buf_.size()), message);
      if (size == 0) return;
      out = std::span<const std::uint8_t>(junk_buf_.data(), size);
      break;
    }
  }
  if (server_->send_raw(out) == hal::Status::kOk) ++junk_sent_[static_cast<std::size_t>(kind)];
}

bool FriTap::outgoing(std::span<const std::uint8_t> datagram) noexcept {
  // Junk only while commanding: that is when acting on it would move the arm, and the client is
  // certainly there to receive (and count) every one.
  const bool junk = junk_.probability > 0.0 && server_ != nullptr &&
                    server_->session() == fri::Session::kCommandingActive &&
                    junk_rng_.chance(junk_.probability);
  if (to_client_.transparent()) {
    if (!junk) return true;
    // The genuine message first, its junk after it (same sequence counter: never newer).
    if (server_->send_raw(datagram) != hal::Status::kOk) ++send_failures_;
    send_junk(datagram);
    return false;
  }
  const hal::Nanos now = run_ns();
  to_client_.submit(datagram, now);
  // A datagram whose fate is "now, untouched" still goes through the queue: release sends it in
  // order with anything held back that is due.
  (void)release();
  if (junk) send_junk(datagram);
  return false;
}

bool FriTap::incoming(std::span<std::uint8_t> datagram) noexcept {
  return to_robot_.pass_in_place(datagram, run_ns());
}

int FriTap::release() noexcept {
  if (server_ == nullptr) return 0;
  return to_client_.release(run_ns(), [this](std::span<const std::uint8_t> d) {
    if (server_->send_raw(d) != hal::Status::kOk) ++send_failures_;
  });
}

hal::Nanos FriTap::next_release_ns() const noexcept {
  const hal::Nanos t = to_client_.next_release_ns();
  return t == std::numeric_limits<hal::Nanos>::max() ? t : t + start_ns_;
}

}  // namespace juggler::emu
