// libFuzzer target: the FRI monitoring-message decoder (what the client reads from the network),
// under both framings. Properties beyond "no crash, no sanitizer report": an accepted message
// holds only finite joint values and known enums, and re-encoding it yields a message that
// decodes to the same values.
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

void check_finite(const Joints& j) {
  for (const double v : j) require(std::isfinite(v));
}

void one(Framing framing, std::span<const std::uint8_t> datagram) {
  const Unframed u = unframe(framing, datagram);
  if (u.reject != Reject::kNone) return;
  MonitorMsg m;
  if (decode_monitor(u.message, m) != Reject::kNone) return;
  require(m.has_connection_info && m.has_q_measured);
  require(static_cast<int>(m.session) <= 4 && static_cast<int>(m.quality) <= 3);
  check_finite(m.q_measured);
  if (m.has_tau_external) check_finite(m.tau_external);
  if (m.has_ipo_q) check_finite(m.ipo_q);
  // The fields we carry survive our own encoder.
  std::uint8_t buf[kMaxDatagramBytes];
  m.has_robot_info = m.has_robot_info || m.n_drive_states > 0;
  const EncodeResult r = encode_monitor(m, buf);
  require(r.status == EncodeStatus::kOk);
  MonitorMsg back;
  require(decode_monitor(std::span<const std::uint8_t>(buf, r.size), back) == Reject::kNone);
  require(back.seq == m.seq && back.session == m.session && back.q_measured == m.q_measured);
  require(back.has_ipo_q == m.has_ipo_q && (!m.has_ipo_q || back.ipo_q == m.ipo_q));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return juggler::fuzz::each_framing(data, size, one);
}
