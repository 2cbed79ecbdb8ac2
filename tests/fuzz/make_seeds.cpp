// Writes the seed corpus (tests/fuzz/corpus/): valid FRI messages in every session state, packed
// and unpacked joint values, FRI 2.x framing, and a few near misses. Run once; output committed.
//   cmake --build --preset release --target juggler_fuzz_make_seeds
//   build/release/bin/juggler_fuzz_make_seeds tests/fuzz/corpus
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "juggler/fri/codec.hpp"
#include "juggler/fri/framing.hpp"

using namespace juggler::fri;

namespace {

void write(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> framed(Framing f, const std::vector<std::uint8_t>& message) {
  std::vector<std::uint8_t> d(kMaxDatagramBytes);
  auto region = message_region(f, d);
  std::copy(message.begin(), message.end(), region.begin());
  d.resize(frame(f, d, message.size()));
  return d;
}

// Rewrites unpacked JointValues (runs of tag 0x09 + 8 bytes inside a length-delimited field)
// would need a parser; instead a packed variant is built by hand for one message.
std::vector<std::uint8_t> packed_monitor() {
  std::vector<std::uint8_t> b;
  auto varint = [&](std::uint64_t v) {
    while (v >= 0x80) {
      b.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    b.push_back(static_cast<std::uint8_t>(v));
  };
  // header
  std::vector<std::uint8_t> h;
  {
    std::vector<std::uint8_t> save;
    save.swap(b);
    varint(0x08);
    varint(kMonitorMessageId);
    varint(0x10);
    varint(3);
    varint(0x18);
    varint(2);
    h.swap(b);
    b.swap(save);
  }
  b.push_back(0x0A);
  varint(h.size());
  b.insert(b.end(), h.begin(), h.end());
  // monitorData { measuredJointPosition { value packed } }
  std::vector<std::uint8_t> jv = {0x0A, 56};
  for (int i = 0; i < 7; ++i) {
    const double v = 0.1 * i;
    std::uint64_t raw;
    std::memcpy(&raw, &v, 8);
    for (int k = 0; k < 8; ++k) jv.push_back(static_cast<std::uint8_t>(raw >> (8 * k)));
  }
  std::vector<std::uint8_t> md = {0x0A, static_cast<std::uint8_t>(jv.size())};
  md.insert(md.end(), jv.begin(), jv.end());
  b.push_back(0x1A);
  varint(md.size());
  b.insert(b.end(), md.begin(), md.end());
  // connectionInfo { sessionState 4, quality 3 }
  const std::vector<std::uint8_t> ci = {0x08, 4, 0x10, 3};
  b.push_back(0x22);
  varint(ci.size());
  b.insert(b.end(), ci.begin(), ci.end());
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const std::string root = argv[1];
  int n = 0;
  for (int s = 0; s <= 4; ++s) {
    MonitorMsg m;
    m.seq = static_cast<std::uint32_t>(100 + s);
    m.has_robot_info = m.has_safety = m.has_operation_mode = m.has_control_mode = true;
    m.n_drive_states = 7;
    m.session = static_cast<Session>(s);
    m.quality = static_cast<Quality>(s % 4);
    m.has_send_period = m.has_receive_multiplier = true;
    m.send_period_ms = 2;
    m.receive_multiplier = 1;
    m.has_tau_measured = m.has_tau_external = m.has_q_commanded = m.has_stamp = true;
    for (std::size_t i = 0; i < 7; ++i) {
      m.q_measured[i] = 0.1 * static_cast<double>(i);
      m.tau_external[i] = -0.5;
    }
    m.has_ipo = m.has_ipo_q = m.has_client_command_mode = m.has_overlay_type = true;
    m.has_tracking_performance = s == 4;
    m.tracking_performance = 1.0;
    m.ipo_q = m.q_measured;
    std::vector<std::uint8_t> buf(kMaxDatagramBytes);
    const EncodeResult r = encode_monitor(m, buf);
    buf.resize(r.size);
    write(root + "/fri_monitor/session" + std::to_string(s), buf);
    write(root + "/fri_monitor/session" + std::to_string(s) + "_fri2",
          framed(Framing::kFri2LengthCrc, buf));
    n += 2;
  }
  write(root + "/fri_monitor/packed", packed_monitor());
  ++n;

  CommandMsg c;
  c.seq = 1;
  c.reflected_seq = 104;
  std::vector<std::uint8_t> buf(kMaxDatagramBytes);
  EncodeResult r = encode_command(c, buf);
  write(root + "/fri_command/header_only",
        std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(r.size)));
  c.has_joint_position = true;
  for (std::size_t i = 0; i < 7; ++i) c.q[i] = -0.2 * static_cast<double>(i);
  r = encode_command(c, buf);
  const std::vector<std::uint8_t> pos(buf.begin(), buf.begin() + static_cast<long>(r.size));
  write(root + "/fri_command/position", pos);
  write(root + "/fri_command/position_fri2", framed(Framing::kFri2LengthCrc, pos));
  c.has_joint_torque = true;
  r = encode_command(c, buf);
  write(root + "/fri_command/position_torque",
        std::vector<std::uint8_t>(buf.begin(), buf.begin() + static_cast<long>(r.size)));
  n += 4;
  std::printf("wrote %d seeds\n", n);
  return 0;
}
