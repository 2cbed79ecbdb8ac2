#pragma once
// A minimal protobuf writer for tests: builds FRI messages byte by byte from the field table
// (drivers/fri/README.md), independent of nanopb and of our encoder.
#include <cstdint>
#include <cstring>
#include <vector>

namespace juggler::fri::testing {

class Wire {
 public:
  std::vector<std::uint8_t> bytes;

  Wire& varint(std::uint64_t v) {
    while (v >= 0x80) {
      bytes.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    bytes.push_back(static_cast<std::uint8_t>(v));
    return *this;
  }
  Wire& tag(std::uint32_t field, std::uint32_t wire_type) {
    return varint((field << 3) | wire_type);
  }
  Wire& u(std::uint32_t field, std::uint64_t v) { return tag(field, 0).varint(v); }
  Wire& d(std::uint32_t field, double v) {
    tag(field, 1);
    std::uint64_t raw = 0;
    std::memcpy(&raw, &v, sizeof raw);
    for (int i = 0; i < 8; ++i) bytes.push_back(static_cast<std::uint8_t>(raw >> (8 * i)));
    return *this;
  }
  Wire& msg(std::uint32_t field, const Wire& sub) {
    tag(field, 2).varint(sub.bytes.size());
    bytes.insert(bytes.end(), sub.bytes.begin(), sub.bytes.end());
    return *this;
  }
  Wire& str(std::uint32_t field, const std::string& s) {
    tag(field, 2).varint(s.size());
    bytes.insert(bytes.end(), s.begin(), s.end());
    return *this;
  }
  /// JointValues: field 1 repeated double, unpacked (one tag per value) or packed.
  static Wire joints(const std::vector<double>& v, bool packed) {
    Wire w;
    if (!packed) {
      for (const double x : v) w.d(1, x);
      return w;
    }
    w.tag(1, 2).varint(v.size() * 8);
    for (const double x : v) {
      std::uint64_t raw = 0;
      std::memcpy(&raw, &x, sizeof raw);
      for (int i = 0; i < 8; ++i) w.bytes.push_back(static_cast<std::uint8_t>(raw >> (8 * i)));
    }
    return w;
  }
  static Wire header(std::uint32_t id, std::uint32_t seq, std::uint32_t reflected) {
    Wire w;
    w.u(1, id).u(2, seq).u(3, reflected);
    return w;
  }
};

}  // namespace juggler::fri::testing
