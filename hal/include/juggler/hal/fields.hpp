#pragma once
// Counter structs flattened into the run summary's name/value pairs. Each counter struct lists
// its own summary fields once, in a `for_each_field(const Counters&, F&& f)` beside it that calls
// `f(std::string_view name, number)` per field (most through `named_fields`); `append_fields`
// turns that list into pairs. Not for the loop.
#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace juggler::hal {

/// Space-separated field names, as a template argument: `named_fields<"a b c">(f, x, y, z)`.
template <std::size_t N>
struct FieldNames {
  char text[N]{};
  consteval FieldNames(const char (&s)[N]) {  // NOLINT: implicit, for the literal
    for (std::size_t i = 0; i < N; ++i) text[i] = s[i];
  }
  [[nodiscard]] consteval std::size_t count() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i + 1 < N; ++i) {
      if (text[i] != ' ' && (i == 0 || text[i - 1] == ' ')) ++n;
    }
    return n;
  }
};

/// Calls `f(name, value)` for each value with its name from `names`, in order; a count that
/// differs is a compile error.
template <FieldNames names, class F, class... Values>
void named_fields(F&& f, const Values&... values) {
  static_assert(names.count() == sizeof...(Values), "one name per field");
  std::string_view rest(names.text);
  const auto next = [&rest] {
    rest.remove_prefix(std::min(rest.find_first_not_of(' '), rest.size()));
    const std::string_view name = rest.substr(0, rest.find(' '));
    rest.remove_prefix(name.size());
    return name;
  };
  (f(next(), values), ...);
}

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
