#pragma once
// The FRI decoders' fuzz targets run one check per framing over the same datagram.
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/fri/framing.hpp"

namespace juggler::fuzz {

/// Calls `one(framing, datagram)` for each framing the FRI codec reads; the fuzz entry's result.
template <typename One>
int each_framing(const std::uint8_t* data, std::size_t size, One one) {
  const std::span<const std::uint8_t> datagram(data, size);
  one(fri::Framing::kFri1Bare, datagram);
  one(fri::Framing::kFri2LengthCrc, datagram);
  return 0;
}

}  // namespace juggler::fuzz
