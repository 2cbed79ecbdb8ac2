#pragma once
// The one JSON library of the summaries (`juggler --summary`, `juggler-emulator --summary`):
// nlohmann::json from Debian, keys in the order they were written.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

namespace juggler::common {

using Json = nlohmann::ordered_json;

/// A figure as the summaries write it: 9 significant digits, a whole number as an integer, a
/// non-finite one as null.
[[nodiscard]] inline Json json_number(double x) {
  if (!std::isfinite(x)) return nullptr;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  const double rounded = std::strtod(buf, nullptr);
  if (rounded == std::floor(rounded) && std::abs(rounded) < 9007199254740992.0) {  // 2^53
    return static_cast<std::int64_t>(rounded);
  }
  return rounded;
}

/// A number read back (null, or absent: NaN).
[[nodiscard]] inline double json_double(const Json& j) {
  return j.is_number() ? j.get<double>() : std::nan("");
}

}  // namespace juggler::common
