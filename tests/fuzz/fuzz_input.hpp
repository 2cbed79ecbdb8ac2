#pragma once
// What the fuzz targets share: reading typed fields off the fuzzer's bytes, and a property check
// that stops the run where it fails (libFuzzer then keeps the input).
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace juggler::fuzz {

/// Takes fixed-size fields off the front of the input, in order; false once too few bytes are left.
struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  template <typename T>
  bool get(T& out) {
    if (n < sizeof(T)) return false;
    std::memcpy(&out, p, sizeof(T));
    p += sizeof(T);
    n -= sizeof(T);
    return true;
  }
};

/// A property of the target: traps (a crash libFuzzer reports) when it does not hold.
inline void require(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace juggler::fuzz
