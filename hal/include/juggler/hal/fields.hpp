#pragma once
// Counter structs flattened into the run summary's name/value pairs. Each counter struct lists
// its own summary fields once, in a `for_each_field(const Counters&, F&& f)` beside it that calls
// `f(std::string_view name, number)` per field; this turns that list into pairs. Not for the loop.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace juggler::hal {

/// Name/value pairs of a summary, in order.
using Figures = std::vector<std::pair<std::string, double>>;

/// Appends `prefix` + name for every field `each(f)` enumerates (`each` calls `f(name, value)`).
template <class Each>
void append_fields_of(Figures& out, std::string_view prefix, Each&& each) {
  each([&](std::string_view name, auto value) {
    out.emplace_back(std::string(prefix).append(name), static_cast<double>(value));
  });
}

/// Appends `prefix` + name for every field of `counters` (its `for_each_field`).
template <class Counters>
void append_fields(Figures& out, std::string_view prefix, const Counters& counters) {
  append_fields_of(out, prefix, [&](auto&& f) { for_each_field(counters, f); });
}

}  // namespace juggler::hal
