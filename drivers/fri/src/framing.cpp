#include "juggler/fri/framing.hpp"

#include <array>

namespace juggler::fri {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) != 0 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[i] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();

std::uint32_t read_le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
void write_le32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (const std::uint8_t b : bytes) c = kCrcTable[(c ^ b) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

Unframed unframe(Framing f, std::span<const std::uint8_t> datagram) noexcept {
  if (datagram.size() > kMaxDatagramBytes) return {Reject::kTooLong, {}};
  const std::size_t overhead = frame_header_bytes(f) + frame_trailer_bytes(f);
  if (datagram.size() <= overhead) return {Reject::kTooShort, {}};
  if (f == Framing::kFri1Bare) return {Reject::kNone, datagram};
  const std::uint32_t length = read_le32(datagram.data());
  if (length != datagram.size() - overhead) return {Reject::kFraming, {}};
  const auto message = datagram.subspan(4, length);
  if (read_le32(datagram.data() + 4 + length) != crc32(message)) return {Reject::kFraming, {}};
  return {Reject::kNone, message};
}

std::span<std::uint8_t> message_region(Framing f, std::span<std::uint8_t> datagram) noexcept {
  const std::size_t overhead = frame_header_bytes(f) + frame_trailer_bytes(f);
  if (datagram.size() <= overhead) return {};
  return datagram.subspan(frame_header_bytes(f), datagram.size() - overhead);
}

std::size_t frame(Framing f, std::span<std::uint8_t> datagram, std::size_t message_bytes) noexcept {
  const std::size_t total = message_bytes + frame_header_bytes(f) + frame_trailer_bytes(f);
  if (total > datagram.size() || total > kMaxDatagramBytes) return 0;
  if (f == Framing::kFri2LengthCrc) {
    write_le32(datagram.data(), static_cast<std::uint32_t>(message_bytes));
    write_le32(datagram.data() + 4 + message_bytes, crc32(datagram.subspan(4, message_bytes)));
  }
  return total;
}

}  // namespace juggler::fri
