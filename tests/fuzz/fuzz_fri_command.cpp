// libFuzzer target: the FRI command-message decoder (what the robot side reads), both framings.
// An accepted command holds finite positions and round-trips through our encoder.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"

using namespace juggler::fri;

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

void one(Framing framing, std::span<const std::uint8_t> datagram) {
  const Unframed u = unframe(framing, datagram);
  if (u.reject != Reject::kNone) return;
  CommandMsg c;
  if (decode_command(u.message, c) != Reject::kNone) return;
  if (c.has_joint_position) {
    for (const double v : c.q) check(std::isfinite(v));
  }
  std::uint8_t buf[kMaxDatagramBytes];
  const EncodeResult r = encode_command(c, buf);
  check(r.status == EncodeStatus::kOk);
  CommandMsg back;
  check(decode_command(std::span<const std::uint8_t>(buf, r.size), back) == Reject::kNone);
  check(back.reflected_seq == c.reflected_seq && back.has_joint_position == c.has_joint_position);
  check(!c.has_joint_position || back.q == c.q);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> datagram(data, size);
  one(Framing::kFri1Bare, datagram);
  one(Framing::kFri2LengthCrc, datagram);
  return 0;
}
