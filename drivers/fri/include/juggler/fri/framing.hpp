#pragma once
// How one protobuf message sits in a UDP datagram: the replaceable layer under the codec.
//
// - kFri1Bare (Sunrise.OS 1.x, what we target): the datagram is the bare message.
// - kFri2LengthCrc (Sunrise.OS 2.x framing only): a 4-byte little-endian message length, the
//   message, a 4-byte little-endian CRC-32 (zlib polynomial) over the message bytes. Implemented
//   and unit-tested against itself only; FRI 2.x also changes the schema, which we do not support,
//   and whether the CRC covers the length too has not been checked against a 2.x controller.
//
// All functions are noexcept, allocation-free and safe on any thread.
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/fri/codec.hpp"

namespace juggler::fri {

enum class Framing : std::uint8_t { kFri1Bare, kFri2LengthCrc };

/// Bytes before the message in a datagram.
[[nodiscard]] constexpr std::size_t frame_header_bytes(Framing f) noexcept {
  return f == Framing::kFri2LengthCrc ? 4 : 0;
}
/// Bytes after the message in a datagram.
[[nodiscard]] constexpr std::size_t frame_trailer_bytes(Framing f) noexcept {
  return f == Framing::kFri2LengthCrc ? 4 : 0;
}

struct Unframed {
  Reject reject = Reject::kNone;          ///< kNone, kTooShort, kTooLong or kFraming
  std::span<const std::uint8_t> message;  ///< the message bytes inside the datagram
};

/// Finds the message inside a received datagram (a view into `datagram`, no copy).
[[nodiscard]] Unframed unframe(Framing f, std::span<const std::uint8_t> datagram) noexcept;

/// The region of `datagram` the codec should encode the message into.
[[nodiscard]] std::span<std::uint8_t> message_region(Framing f,
                                                     std::span<std::uint8_t> datagram) noexcept;

/// Completes a datagram whose message (`message_bytes` long) was encoded into message_region().
/// Returns the datagram's size, 0 if it does not fit.
[[nodiscard]] std::size_t frame(Framing f, std::span<std::uint8_t> datagram,
                                std::size_t message_bytes) noexcept;

/// CRC-32, zlib polynomial (reflected 0xEDB88320, init and final xor 0xFFFFFFFF).
[[nodiscard]] std::uint32_t crc32(std::span<const std::uint8_t> bytes) noexcept;

}  // namespace juggler::fri
