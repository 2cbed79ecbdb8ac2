// The `can:` section schemas (docs/can.md lists every key).
#include "juggler/can/can_config.hpp"

#include <net/if.h>
#include <charconv>

namespace juggler::can {
namespace {

using cfg::closed;
using cfg::Map;
using cfg::Presence;
using cfg::up_to;

void read_interface(Map& m, std::string& out) {
  m.optional("interface", out);
  if (out.empty() || out.size() >= IFNAMSIZ || out.find_first_of(" /:") != std::string::npos) {
    cfg::fail(m.where("interface"), m.path_of("interface"),
              "expected a network interface name (vcan0, can0, ...), got \"" + out + "\"");
  }
}

// An 11-bit id, decimal or 0x-hex (the cfg reader's integers are decimal only).
void read_id_base(Map& m, std::uint32_t& out) {
  const cfg::Tree* v = m.take("id_base", Presence::kOptional);
  if (v == nullptr) return;
  const std::string key = m.path_of("id_base");
  const std::string& text = v->text;
  unsigned long value = 0;
  bool ok = v->kind == cfg::Tree::Kind::kScalar && !v->quoted && !text.empty();
  if (ok) {
    const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
    const char* begin = text.data() + (hex ? 2 : 0);
    const auto [end, error] =
        std::from_chars(begin, text.data() + text.size(), value, hex ? 16 : 10);
    ok = error == std::errc() && end == text.data() + text.size() && value <= 0x7FF;
  }
  if (!ok || !valid_id_base(static_cast<std::uint32_t>(value))) {
    cfg::fail(v->origin, key,
              "expected an even 11-bit CAN id (decimal or 0x...) at most 0x7E0, so that the 32 "
              "ids of trackers 0..15 fit, got " +
                  cfg::describe(*v));
  }
  out = static_cast<std::uint32_t>(value);
}

}  // namespace

void read_can_section(Map& m, CanParams& p) {
  read_interface(m, p.interface);
  AssemblerParams& c = p.check;
  read_id_base(m, c.id_base);
  if (const cfg::Tree* list = m.take("trackers", Presence::kOptional)) {
    const std::string key = m.path_of("trackers");
    if (list->kind != cfg::Tree::Kind::kList || list->items.empty() ||
        list->items.size() > kMaxTrackers) {
      cfg::fail(list->origin, key,
                "expected a list of 1 to 8 tracker ids (0..15), got " + cfg::describe(*list));
    }
    c.tracker_count = list->items.size();
    for (std::size_t i = 0; i < list->items.size(); ++i) {
      int id = 0;
      cfg::convert(list->items[i], key + "[" + std::to_string(i) + "]", id,
                   closed(0, kMaxTrackerId));
      for (std::size_t j = 0; j < i; ++j) {
        if (c.tracker_ids[j] == static_cast<std::uint32_t>(id)) {
          cfg::fail(list->items[i].origin, key,
                    "expected distinct tracker ids, got " + std::to_string(id) + " twice");
        }
      }
      c.tracker_ids[i] = static_cast<std::uint32_t>(id);
    }
  }
  double max_age_s = hal::to_seconds(c.max_age_ns);
  m.optional("max_age_s", max_age_s, up_to(hal::to_seconds(kMaxAgeNs)));
  c.max_age_ns = hal::to_nanos(max_age_s);
  double pair_s = hal::to_seconds(c.pair_window_ns);
  m.optional("pair_window_s", pair_s, up_to(10.0));
  c.pair_window_ns = hal::to_nanos(pair_s);
  m.optional("max_abs_position_m", c.max_abs_position_m, up_to(kMaxAbsPositionM));
  m.optional("max_sigma_m", c.max_sigma_m, up_to(kMaxSigmaM));
  int quality = c.min_quality_pct;
  m.optional("min_quality_pct", quality, closed(1, kMaxQualityPct));
  c.min_quality_pct = static_cast<std::uint8_t>(quality);
  int jump = static_cast<int>(c.max_counter_jump);
  m.optional("max_counter_jump", jump, closed(1, 127));
  c.max_counter_jump = static_cast<std::uint32_t>(jump);
  double silent_s = hal::to_seconds(c.silent_timeout_ns);
  m.optional("silent_timeout_s", silent_s, up_to(60.0));
  c.silent_timeout_ns = hal::to_nanos(silent_s);
  m.optional("kernel_filter", p.kernel_filter);
  m.optional("error_frames", p.error_frames);
}

void read_can_publisher_section(Map& m, CanPublisherParams& p) {
  read_interface(m, p.interface);
  read_id_base(m, p.id_base);
  int tracker = static_cast<int>(p.tracker_id);
  m.optional("tracker_id", tracker, closed(0, kMaxTrackerId));
  p.tracker_id = static_cast<std::uint32_t>(tracker);
}

}  // namespace juggler::can
