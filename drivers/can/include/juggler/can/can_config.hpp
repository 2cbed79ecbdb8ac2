#pragma once
// The `can:` config sections, read with the strict cfg tree reader (errors are one line,
// `FILE:LINE: KEY: expected ..., got ...`). Start-up only; throws cfg::ConfigError.
//   source (hil.can, lab.can): interface, id_base, trackers, max_age_s, pair_window_s,
//   max_abs_position_m,
//     max_sigma_m, min_quality_pct, max_counter_jump, silent_timeout_s, kernel_filter,
//     error_frames
//   publisher (the emulator's can): interface, id_base, tracker_id
#include "juggler/can/params.hpp"
#include "juggler/cfg/tree.hpp"

namespace juggler::can {

void read_can_section(cfg::Map& m, CanParams& out);
void read_can_publisher_section(cfg::Map& m, CanPublisherParams& out);

}  // namespace juggler::can
