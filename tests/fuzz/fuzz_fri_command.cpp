// libFuzzer target: the FRI command-message decoder (what the robot side reads), both framings.
// An accepted command holds finite positions and round-trips through our encoder.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"

#include "fri_fuzz.hpp"
#include "fuzz_input.hpp"

using namespace juggler::fri;

namespace {

using juggler::fuzz::require;

void one(Framing framing, std::span<const std::uint8_t> datagram) {
  const Unframed u = unframe(framing, datagram);
  if (u.reject != Reject::kNone) return;
  CommandMsg c;
  if (decode_command(u.message, c) != Reject::kNone) return;
  if (c.has_joint_position) {
    for (const double v : c.q) require(std::isfinite(v));
  }
  std::uint8_t buf[kMaxDatagramBytes];
  const EncodeResult r = encode_command(c, buf);
  require(r.status == EncodeStatus::kOk);
  CommandMsg back;
  require(decode_command(std::span<const std::uint8_t>(buf, r.size), back) == Reject::kNone);
  require(back.reflected_seq == c.reflected_seq && back.has_joint_position == c.has_joint_position);
  require(!c.has_joint_position || back.q == c.q);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return juggler::fuzz::each_framing(data, size, one);
}
