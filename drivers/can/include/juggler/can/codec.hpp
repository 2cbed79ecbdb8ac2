#pragma once
// The ball tracker's CAN protocol (docs/protocol.md, "The ball over CAN"; cfg/can/ball.dbc): one
// sample in two classic CAN frames, and their encoding and decoding. Pure: no sockets, no heap, no
// clock reads; every function is noexcept and may be called from any thread.
//
// Per tracker t (0..15) and base id B (default 0x300), both 11-bit standard frames, DLC 8, every
// multi-byte field little-endian (Intel):
//   BallPos    id B + 2t:      [0] CRC  [1] counter  [2..3] x  [4..5] y  [6..7] z
//                              x, y, z int16, 0.1 mm per bit, +-3.2767 m, -32768 = not available
//   BallStatus id B + 2t + 1:  [0] CRC  [1] counter  [2..3] age at send, uint16, 10 us per bit
//                              (0..655.34 ms, 0xFFFF n/a)  [4..5] sigma, uint16, 10 um per bit
//                              (0.01..655.34 mm; 0 and 0xFFFF n/a)  [6] quality, uint8, % (0: no
//                              ball seen; 101..255 invalid)  [7] reserved, sent 0, ignored
// Both frames of a sample carry the same counter (0..255, +1 per sample, wrapping). The CRC is
// CRC-8/SAE-J1850 (AUTOSAR Crc_CalculateCRC8: polynomial 0x1D, init 0xFF, xor-out 0xFF, not
// reflected; check value 0x4B for "123456789") over the frame's 11-bit id as two bytes (low byte
// first, as AUTOSAR E2E's data id) followed by payload bytes 1..7.
#include <array>
#include <cstddef>
#include <cstdint>

#include "juggler/hal/types.hpp"

namespace juggler::can {

using hal::Nanos;

// Linux's can_id flag bits (linux/can.h), kept here so that the codec needs no kernel header.
inline constexpr std::uint32_t kEffFlag = 0x80000000u;  ///< 29-bit extended frame
inline constexpr std::uint32_t kRtrFlag = 0x40000000u;  ///< remote transmission request
inline constexpr std::uint32_t kErrFlag = 0x20000000u;  ///< error frame (from the controller)
inline constexpr std::uint32_t kSffMask = 0x7FFu;

inline constexpr std::uint32_t kDefaultIdBase = 0x300;
inline constexpr std::uint32_t kMaxTrackerId = 15;
inline constexpr std::uint8_t kDlc = 8;

inline constexpr double kPositionLsbM = 1e-4;  ///< 0.1 mm per bit
inline constexpr double kSigmaLsbM = 1e-5;     ///< 10 um per bit
inline constexpr Nanos kAgeLsbNs = 10'000;     ///< 10 us per bit
inline constexpr std::int16_t kPositionNotAvailable = -32768;
inline constexpr std::uint16_t kU16NotAvailable = 0xFFFF;
inline constexpr double kMaxAbsPositionM = 32767 * kPositionLsbM;  ///< 3.2767 m
inline constexpr Nanos kMaxAgeNs = 65534 * kAgeLsbNs;              ///< 655.34 ms
inline constexpr double kMaxSigmaM = 65534 * kSigmaLsbM;           ///< 655.34 mm
inline constexpr std::uint8_t kMaxQualityPct = 100;

/// One classic CAN frame as SocketCAN carries it: `id` with Linux's flag bits, `dlc` 0..8 (a
/// received DLC above 8 is kept as is so it can be rejected), `data` the payload.
struct Frame {
  std::uint32_t id = 0;
  std::uint8_t dlc = 0;
  std::array<std::uint8_t, 8> data{};
};

/// CRC-8/SAE-J1850 of `n` bytes (init 0xFF, xor-out 0xFF).
[[nodiscard]] std::uint8_t crc8_sae_j1850(const std::uint8_t* bytes, std::size_t n) noexcept;
/// The protocol's CRC of one frame: over the 11-bit id (low byte, high byte), then data[1..7].
[[nodiscard]] std::uint8_t frame_crc(std::uint32_t id11,
                                     const std::array<std::uint8_t, 8>& data) noexcept;

[[nodiscard]] constexpr std::uint32_t position_id(std::uint32_t id_base,
                                                  std::uint32_t tracker) noexcept {
  return id_base + 2 * tracker;
}
[[nodiscard]] constexpr std::uint32_t status_id(std::uint32_t id_base,
                                                std::uint32_t tracker) noexcept {
  return id_base + 2 * tracker + 1;
}
/// True when `id_base` leaves room for every tracker id (0..15) below 0x800.
[[nodiscard]] constexpr bool valid_id_base(std::uint32_t id_base) noexcept {
  return id_base % 2 == 0 && status_id(id_base, kMaxTrackerId) <= kSffMask;
}

/// One sample in engineering units, as a tracker hands it to the encoder.
struct TrackerSample {
  std::uint32_t tracker_id = 1;
  std::uint8_t counter = 0;
  double position_m[3] = {0, 0, 0};  ///< in the tracker frame (the juggler's: the robot base frame)
  Nanos age_ns = 0;                  ///< capture to hand-over to the CAN controller
  double sigma_m = 0.001;            ///< one-sigma position noise per axis
  std::uint8_t quality_pct = 100;    ///< 0: no ball seen (the frames are then a heartbeat)
};

/// Writes the sample's two frames (BallPos, BallStatus), CRCs included. A value the wire cannot
/// carry (|x| > 3.2767 m, an age outside 0..655.34 ms, a sigma above 655.34 mm, anything
/// non-finite) goes out as "not available", which a receiver rejects; a positive sigma below one
/// bit is sent as one bit; quality above 100 is sent as 100.
void encode(const TrackerSample& sample, std::uint32_t id_base, Frame& position_frame,
            Frame& status_frame) noexcept;

/// The raw fields of one frame pair, as on the wire.
struct RawSample {
  std::uint32_t tracker_id = 0;
  std::uint8_t counter = 0;
  std::int16_t position[3] = {0, 0, 0};
  std::uint16_t age = 0;
  std::uint16_t sigma = 0;
  std::uint8_t quality = 0;
};
[[nodiscard]] RawSample raw_fields(std::uint32_t tracker, const Frame& position_frame,
                                   const Frame& status_frame) noexcept;

}  // namespace juggler::can
