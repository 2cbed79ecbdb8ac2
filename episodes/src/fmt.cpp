#include "juggler/episodes/fmt.hpp"

#include <cmath>
#include <cstdio>

namespace juggler::episodes {

// Out of line: inlined into string concatenations, GCC 12 at -O3 misreports -Wrestrict.
std::string fmt(double v, const char* format) {
  if (!std::isfinite(v)) return "nan";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace juggler::episodes
