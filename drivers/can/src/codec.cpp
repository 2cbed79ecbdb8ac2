#include "juggler/can/codec.hpp"

#include <cmath>

namespace juggler::can {

std::uint8_t crc8_sae_j1850(const std::uint8_t* bytes, std::size_t n) noexcept {
  std::uint8_t crc = 0xFF;
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ bytes[i]);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80) != 0 ? static_cast<std::uint8_t>((crc << 1) ^ 0x1D)
                              : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return static_cast<std::uint8_t>(crc ^ 0xFF);
}

std::uint8_t frame_crc(std::uint32_t id11, const std::array<std::uint8_t, 8>& data) noexcept {
  std::array<std::uint8_t, 9> bytes{};
  bytes[0] = static_cast<std::uint8_t>(id11 & 0xFF);
  bytes[1] = static_cast<std::uint8_t>((id11 >> 8) & 0x07);
  for (std::size_t i = 1; i < 8; ++i) bytes[i + 1] = data[i];
  return crc8_sae_j1850(bytes.data(), bytes.size());
}

namespace {

void put_u16(std::array<std::uint8_t, 8>& d, std::size_t at, std::uint16_t v) noexcept {
  d[at] = static_cast<std::uint8_t>(v & 0xFF);
  d[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
std::uint16_t get_u16(const std::array<std::uint8_t, 8>& d, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(d[at] | (d[at + 1] << 8));
}

std::int16_t encode_position(double x_m) noexcept {
  if (!std::isfinite(x_m)) return kPositionNotAvailable;
  const double bits = std::round(x_m / kPositionLsbM);
  if (bits < -32767.0 || bits > 32767.0) return kPositionNotAvailable;
  return static_cast<std::int16_t>(bits);
}

std::uint16_t encode_age(Nanos age_ns) noexcept {
  if (age_ns < 0) return kU16NotAvailable;
  const Nanos bits = (age_ns + kAgeLsbNs / 2) / kAgeLsbNs;
  return bits > 65534 ? kU16NotAvailable : static_cast<std::uint16_t>(bits);
}

std::uint16_t encode_sigma(double sigma_m) noexcept {
  if (!std::isfinite(sigma_m) || !(sigma_m > 0.0)) return 0;  // "not available"
  const double bits = std::round(sigma_m / kSigmaLsbM);
  if (bits > 65534.0) return kU16NotAvailable;
  return bits < 1.0 ? 1 : static_cast<std::uint16_t>(bits);
}

}  // namespace

void encode(const TrackerSample& s, std::uint32_t id_base, Frame& pos, Frame& status) noexcept {
  pos = Frame{};
  status = Frame{};
  pos.id = position_id(id_base, s.tracker_id) & kSffMask;
  status.id = status_id(id_base, s.tracker_id) & kSffMask;
  pos.dlc = status.dlc = kDlc;
  pos.data[1] = status.data[1] = s.counter;
  for (std::size_t k = 0; k < 3; ++k) {
    put_u16(pos.data, 2 + 2 * k, static_cast<std::uint16_t>(encode_position(s.position_m[k])));
  }
  put_u16(status.data, 2, encode_age(s.age_ns));
  put_u16(status.data, 4, encode_sigma(s.sigma_m));
  status.data[6] = s.quality_pct > kMaxQualityPct ? kMaxQualityPct : s.quality_pct;
  status.data[7] = 0;
  pos.data[0] = frame_crc(pos.id, pos.data);
  status.data[0] = frame_crc(status.id, status.data);
}

RawSample raw_fields(std::uint32_t tracker, const Frame& pos, const Frame& status) noexcept {
  RawSample r;
  r.tracker_id = tracker;
  r.counter = status.data[1];
  for (std::size_t k = 0; k < 3; ++k) {
    r.position[k] = static_cast<std::int16_t>(get_u16(pos.data, 2 + 2 * k));
  }
  r.age = get_u16(status.data, 2);
  r.sigma = get_u16(status.data, 4);
  r.quality = status.data[6];
  return r;
}

}  // namespace juggler::can
