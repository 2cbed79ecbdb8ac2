#pragma once
// A figure as the campaign's tables and command lines write it.
#include <string>

namespace juggler::episodes {

/// `v` with `format` (six significant digits by default); "nan" when not finite.
[[nodiscard]] std::string fmt(double v, const char* format = "%.6g");

}  // namespace juggler::episodes
