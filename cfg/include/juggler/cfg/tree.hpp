#pragma once
// The strict YAML reader every config schema uses (the common config in juggler_cfg, each
// backend's own section, the emulator's config): a YAML tree that remembers the file and line of
// every key, the loader that follows `base:` and deep-merges, `--set` overrides, and typed readers
// whose errors are one line, `FILE:LINE: KEY: expected ..., got ...`.
// Start-up only: everything here allocates and throws ConfigError.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace juggler::cfg {

/// A config that cannot be used. `what()` is one line for the operator:
/// `FILE:LINE: KEY: expected ..., got ...` (LINE is 1-based; 0 when the key is missing).
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The FILE of an error in a `--set` override.
inline constexpr std::string_view kOverrideFile = "--set";

/// Where a key (or a list item) was written.
struct Origin {
  std::string file;
  int line = 0;  ///< 1-based; 0 for `--set` and for a file as a whole
};

/// A parsed value. Maps keep their entries in file order, each with its own origin, so a tree
/// merged from several files still knows where every key came from.
struct Tree {
  enum class Kind : std::uint8_t { kNull, kScalar, kList, kMap };
  Kind kind = Kind::kNull;
  Origin origin;
  std::string text;         ///< kScalar: as written
  bool quoted = false;      ///< kScalar: quoted or tagged !!str
  std::vector<Tree> items;  ///< kList
  struct Entry;
  std::vector<Entry> entries;  ///< kMap

  [[nodiscard]] const Tree* find(std::string_view key) const;
};

struct Tree::Entry {
  std::string key;
  Tree value;
};

/// Throws ConfigError `FILE:LINE: KEY: MESSAGE`, made one line.
[[noreturn]] void fail(const Origin& at, std::string_view key, std::string_view message);

/// `v` as messages print numbers (6 significant digits).
[[nodiscard]] std::string number_text(double v);

/// The value as an error message shows it after "got": `0.5`, `the string "5"`, `a map`, ...
[[nodiscard]] std::string describe(const Tree& value);

/// Parses one YAML file whose top level must be a map. A file that cannot be read is reported at
/// `asked_at` under `key` (the `base:` that named it, say).
[[nodiscard]] Tree read_yaml(const std::string& file, const Origin& asked_at, std::string_view key);

/// read_yaml, then, while the file has a `base: RELATIVE_PATH`, loads that first and merges this
/// file's maps over it (lists and scalars replace).
[[nodiscard]] Tree load_with_base(const std::string& file);

/// Merges a `key.path=value` override (value parsed as YAML) over `root`.
void apply_override(Tree& root, std::string_view assignment);

/// An allowed interval of numbers; open or closed at either end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  bool hi_open = false;

  [[nodiscard]] bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  /// " in [0, 1)", " >= 0", " > 0", or "" for any finite number.
  [[nodiscard]] std::string text() const;
};

inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr Range kAnyValue{};
inline constexpr Range kNonNegative{.lo = 0.0};
inline constexpr Range kPositive{.lo = 0.0, .lo_open = true};
inline constexpr Range kFraction{.lo = 0.0, .hi = 1.0, .lo_open = true};     // (0, 1]
inline constexpr Range kProbability{.lo = 0.0, .hi = 1.0, .hi_open = true};  // [0, 1)
[[nodiscard]] constexpr Range closed(double lo, double hi) { return {.lo = lo, .hi = hi}; }
/// (0, hi]
[[nodiscard]] constexpr Range up_to(double hi) { return {.lo = 0.0, .hi = hi, .lo_open = true}; }

// Typed conversions: each fails with the key, what was expected (with the range) and what was got.
// Numbers must be plain finite scalars: a quoted "5" is a string.
void convert(const Tree& value, const std::string& key, double& out, const Range& range);
void convert(const Tree& value, const std::string& key, int& out, const Range& range);
void convert(const Tree& value, const std::string& key, std::uint64_t& out, const Range& range);
void convert(const Tree& value, const std::string& key, std::string& out);
/// `true` or `false` (plain scalars; `range` is not used).
void convert(const Tree& value, const std::string& key, bool& out, const Range& range);
/// The items of a list of exactly `n`, else fails ("expected a list of 3 numbers, ...").
const std::vector<Tree>& expect_list(const Tree& value, const std::string& key, std::size_t n,
                                     std::string_view noun);
/// The index of the option the scalar names, else fails listing the options.
std::size_t choose(const Tree& value, const std::string& key,
                   const std::vector<std::string_view>& options);

/// A fixed-size vector: a list of exactly N numbers, each in `range`.
template <int N, int Options, int MaxRows, int MaxCols>
void convert(const Tree& value, const std::string& key,
             Eigen::Matrix<double, N, 1, Options, MaxRows, MaxCols>& out, const Range& range) {
  const std::vector<Tree>& items = expect_list(value, key, N, "numbers");
  for (int i = 0; i < N; ++i) {
    convert(items[static_cast<std::size_t>(i)], key + "[" + std::to_string(i) + "]", out[i], range);
  }
}

enum class Presence : std::uint8_t { kRequired, kOptional };

/// Reads one map of the schema. Every key asked for (present or not) is an allowed key; done()
/// then reports any other key in the map as unknown, before a missing required key, so a misspelt
/// key is reported where it was written rather than as the key it was meant to be.
class Map {
 public:
  /// `map` must be a map; `path` is its dotted key ("" for the top level).
  Map(const Tree& map, std::string path);

  /// Reads the sub-map `key` with `read(Map&)`, then checks it with done(). An absent sub-map
  /// reads as empty: its required keys are reported missing at this map.
  template <class Read>
  void section(std::string_view key, Read&& read) {
    Map sub = open(key);
    read(sub);
    sub.done();
  }

  /// Value at `key` and every key inside it are allowed. Returns nullptr when absent (a missing
  /// required key is reported by done()).
  const Tree* take(std::string_view key, Presence presence);

  /// Reads `key` into `out` (left as is when an optional key is absent).
  template <class T>
  void required(std::string_view key, T& out, const Range& range = kAnyValue) {
    read(key, out, range, Presence::kRequired);
  }
  template <class T>
  void optional(std::string_view key, T& out, const Range& range = kAnyValue) {
    read(key, out, range, Presence::kOptional);
  }
  /// Reads a scalar that must name one of `options`.
  template <class T>
  void choice(std::string_view key, T& out,
              std::initializer_list<std::pair<std::string_view, std::type_identity_t<T>>> options,
              Presence presence) {
    if (const Tree* value = take(key, presence)) {
      std::vector<std::string_view> names;
      for (const auto& option : options) names.push_back(option.first);
      out = std::data(options)[choose(*value, path_of(key), names)].second;
    }
  }

  /// A key that was renamed: fails with one line (`FILE:LINE: PATH.OLD: renamed to NEW`) when
  /// `old_key` is written here, so an old file is mended rather than silently read. Call it before
  /// reading `new_key`.
  void renamed(std::string_view old_key, std::string_view new_key) const;

  /// The dotted key of `key` in this map.
  [[nodiscard]] std::string path_of(std::string_view key) const;
  /// Where `key` was written, or where this map was when `key` is absent.
  [[nodiscard]] Origin where(std::string_view key) const;
  /// Fails on the first unknown key, then on the first missing required key.
  void done() const;

 private:
  Map(std::string path, Origin origin);  // an absent map
  Map open(std::string_view key);

  template <class T>
  void read(std::string_view key, T& out, const Range& range, Presence presence) {
    if (const Tree* value = take(key, presence)) {
      if constexpr (std::is_same_v<T, std::string>) {
        convert(*value, path_of(key), out);
      } else {
        convert(*value, path_of(key), out, range);
      }
    }
  }

  const Tree* tree_;  ///< nullptr: the map is absent
  std::string path_;
  Origin origin_;
  std::vector<std::string> allowed_;
  std::optional<std::string> missing_;  ///< the first missing required key
};

}  // namespace juggler::cfg
