#include "juggler/cfg/tree.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace juggler::cfg {
namespace {

namespace fs = std::filesystem;
using Kind = Tree::Kind;

std::string join(const auto& names) {
  std::string out;
  for (const auto& name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

// Levenshtein distance, ignoring case.
std::size_t distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      const std::size_t next = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0U : 1U)});
      diagonal = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

std::string unknown_key_message(std::string_view key, const std::vector<std::string>& allowed) {
  const std::string* closest = nullptr;
  std::size_t best = std::max<std::size_t>(1, key.size() / 3) + 1;
  for (const std::string& name : allowed) {
    if (const std::size_t d = distance(key, name); d < best) {
      best = d;
      closest = &name;
    }
  }
  std::string message = "unknown key";
  if (closest != nullptr) message += " (did you mean " + *closest + "?)";
  if (allowed.empty()) return message + "; expected no keys here";
  return message + "; expected one of " + join(allowed);
}

Tree to_tree(const YAML::Node& node, Origin origin, const std::string& path, bool track_lines) {
  const auto origin_of = [&](const YAML::Mark& mark) {
    return Origin{origin.file, track_lines && !mark.is_null() ? mark.line + 1 : 0};
  };
  Tree tree;
  tree.origin = origin;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      // yaml-cpp tags a plain scalar "?", a quoted one "!". (Tree keeps no YAML::Node: assigning
      // one rebinds the node it refers to, which merging would do.)
      tree.kind = Kind::kScalar;
      tree.text = node.Scalar();
      tree.quoted = node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str";
      break;
    case YAML::NodeType::Sequence:
      tree.kind = Kind::kList;
      for (const YAML::Node& item : node) {
        const std::string item_path = path + "[" + std::to_string(tree.items.size()) + "]";
        tree.items.push_back(to_tree(item, origin_of(item.Mark()), item_path, track_lines));
      }
      break;
    case YAML::NodeType::Map:
      tree.kind = Kind::kMap;
      for (const auto& entry : node) {
        const Origin at = origin_of(entry.first.Mark());
        if (!entry.first.IsScalar()) fail(at, path.empty() ? "key" : path, "expected a plain key");
        const std::string& key = entry.first.Scalar();
        const std::string key_path = path.empty() ? key : path + "." + key;
        if (const Tree* first = tree.find(key)) {
          fail(at, key_path,
               "expected each key once, got it again (first at line " +
                   std::to_string(first->origin.line) + ")");
        }
        tree.entries.push_back({key, to_tree(entry.second, at, key_path, track_lines)});
      }
      break;
    default: break;
  }
  return tree;
}

template <class Int>
void convert_integer(const Tree& value, const std::string& key, Int& out, const Range& range) {
  // Decimal only (yaml-cpp would read 010 as octal).
  long long v = 0;
  bool ok = value.kind == Kind::kScalar && !value.quoted;
  if (ok) {
    const std::string& text = value.text;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
    ok = error == std::errc() && end == text.data() + text.size() && std::in_range<Int>(v) &&
         range.contains(static_cast<double>(v));
  }
  if (!ok) {
    fail(value.origin, key, "expected an integer" + range.text() + ", got " + describe(value));
  }
  out = static_cast<Int>(v);
}

// Maps merge key by key; anything else replaces.
void merge(Tree& into, Tree&& over) {
  if (into.kind != Kind::kMap || over.kind != Kind::kMap) {
    into = std::move(over);
    return;
  }
  for (Tree::Entry& entry : over.entries) {
    const auto it = std::ranges::find(into.entries, entry.key, &Tree::Entry::key);
    if (it != into.entries.end()) {
      merge(it->value, std::move(entry.value));
    } else {
      into.entries.push_back(std::move(entry));
    }
  }
}

Tree load_chain(const std::string& file, const Origin& asked_at, std::string_view key,
                std::vector<fs::path>& loading) {
  Tree tree = read_yaml(file, asked_at, key);
  const auto base = std::ranges::find(tree.entries, "base", &Tree::Entry::key);
  if (base == tree.entries.end()) return tree;

  std::string relative;
  convert(base->value, "base", relative);
  const Origin base_at = base->value.origin;
  tree.entries.erase(base);
  const std::string base_file =
      (fs::path(file).parent_path() / relative).lexically_normal().string();
  std::error_code ec;
  const fs::path id = fs::weakly_canonical(base_file, ec);
  if (std::ranges::find(loading, id) != loading.end()) {
    fail(base_at, "base",
         "expected a file not already being loaded, got a cycle back to " + base_file);
  }
  loading.push_back(id);
  Tree merged = load_chain(base_file, base_at, "base", loading);
  merged.origin = tree.origin;  // a key missing at the top level is missing from this file
  merge(merged, std::move(tree));
  return merged;
}

}  // namespace

const Tree* Tree::find(std::string_view key) const {
  const auto it = std::ranges::find(entries, key, &Tree::Entry::key);
  return it == entries.end() ? nullptr : &it->value;
}

void fail(const Origin& at, std::string_view key, std::string_view message) {
  std::string line = at.file + ":" + std::to_string(at.line) + ": " + std::string(key) + ": ";
  for (const char c : message) {
    if (c == '\n') {
      line += "\\n";
    } else if (c != '\r') {
      line += c;
    }
  }
  throw ConfigError(line);
}

std::string describe(const Tree& value) {
  switch (value.kind) {
    case Kind::kNull: return "null";
    case Kind::kList:
      return "a list of " + std::to_string(value.items.size()) +
             (value.items.size() == 1 ? " item" : " items");
    case Kind::kMap: return "a map";
    case Kind::kScalar: break;
  }
  if (value.quoted) return "the string \"" + value.text + "\"";
  return value.text.empty() ? "an empty value" : value.text;
}

Tree read_yaml(const std::string& file, const Origin& asked_at, std::string_view key) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    const char* why = fs::exists(file, ec) ? "not a regular file" : "no such file";
    fail(asked_at, key, "expected a readable YAML file, got " + file + " (" + why + ")");
  }
  std::ifstream in(file);
  if (!in.is_open()) {
    fail(asked_at, key,
         "expected a readable YAML file, got " + file + " (" + std::strerror(errno) + ")");
  }
  std::stringstream text;
  text << in.rdbuf();
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text.str());
  } catch (const YAML::Exception& e) {
    fail({file, e.mark.line + 1}, "YAML", "expected valid YAML syntax, got " + e.msg);
  }
  if (documents.size() > 1) {
    fail({file, documents[1].Mark().line + 1}, "YAML",
         "expected one document, got " + std::to_string(documents.size()));
  }
  Tree tree = to_tree(documents.empty() ? YAML::Node() : documents.front(), {file, 0}, "", true);
  if (tree.kind != Kind::kMap) {
    fail({file, 0}, "YAML", "expected a map of keys, got " + describe(tree));
  }
  return tree;
}

Tree load_with_base(const std::string& file) {
  std::error_code ec;
  std::vector<fs::path> loading{fs::weakly_canonical(file, ec)};
  return load_chain(file, {file, 0}, "file", loading);
}

void apply_override(Tree& root, std::string_view assignment) {
  const Origin at{std::string(kOverrideFile), 0};
  const std::size_t eq = assignment.find('=');
  const std::string key(assignment.substr(0, eq));
  if (eq == std::string_view::npos) {
    fail(at, key, "expected key.path=value, got no '=' in \"" + key + "\"");
  }
  std::vector<std::string> names;
  for (std::size_t begin = 0;;) {
    const std::size_t dot = key.find('.', begin);
    names.push_back(key.substr(begin, dot - begin));
    if (names.back().empty()) {
      fail(at, assignment, "expected key.path=value, got an empty key name");
    }
    if (dot == std::string::npos) break;
    begin = dot + 1;
  }
  const std::string text(assignment.substr(eq + 1));
  YAML::Node value;
  try {
    value = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail(at, key, "expected a YAML value, got " + text + " (" + e.msg + ")");
  }
  Tree tree = to_tree(value, at, key, false);
  for (auto name = names.rbegin(); name != names.rend(); ++name) {
    Tree parent;
    parent.kind = Kind::kMap;
    parent.origin = at;
    parent.entries.push_back({*name, std::move(tree)});
    tree = std::move(parent);
  }
  merge(root, std::move(tree));
}

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string Range::text() const {
  if (std::isinf(lo) && std::isinf(hi)) return "";
  if (std::isinf(hi)) return (lo_open ? " > " : " >= ") + number_text(lo);
  if (std::isinf(lo)) return (hi_open ? " < " : " <= ") + number_text(hi);
  return std::string(" in ") + (lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) +
         (hi_open ? ")" : "]");
}

void convert(const Tree& value, const std::string& key, double& out, const Range& range) {
  const bool number = value.kind == Kind::kScalar && !value.quoted &&
                      YAML::convert<double>::decode(YAML::Node(value.text), out);
  if (number && !std::isfinite(out)) {
    fail(value.origin, key, "expected a finite number" + range.text() + ", got " + describe(value));
  }
  if (!number || !range.contains(out)) {
    fail(value.origin, key, "expected a number" + range.text() + ", got " + describe(value));
  }
}

void convert(const Tree& value, const std::string& key, int& out, const Range& range) {
  convert_integer(value, key, out, range);
}

void convert(const Tree& value, const std::string& key, std::uint64_t& out, const Range& range) {
  convert_integer(value, key, out, range);
}

void convert(const Tree& value, const std::string& key, std::string& out) {
  if (value.kind != Kind::kScalar) {
    fail(value.origin, key, "expected a string, got " + describe(value));
  }
  out = value.text;
}

void convert(const Tree& value, const std::string& key, bool& out, const Range& /*range*/) {
  if (value.kind == Kind::kScalar && !value.quoted &&
      (value.text == "true" || value.text == "false")) {
    out = value.text == "true";
    return;
  }
  fail(value.origin, key, "expected true or false, got " + describe(value));
}

const std::vector<Tree>& expect_list(const Tree& value, const std::string& key, std::size_t n,
                                     std::string_view noun) {
  if (value.kind != Kind::kList || value.items.size() != n) {
    fail(value.origin, key,
         "expected a list of " + std::to_string(n) + " " + std::string(noun) + ", got " +
             describe(value));
  }
  return value.items;
}

std::size_t choose(const Tree& value, const std::string& key,
                   const std::vector<std::string_view>& options) {
  if (value.kind == Kind::kScalar) {
    const auto it = std::ranges::find(options, value.text);
    if (it != options.end()) return static_cast<std::size_t>(it - options.begin());
  }
  fail(value.origin, key, "expected one of " + join(options) + ", got " + describe(value));
}

Map::Map(const Tree& map, std::string path)
    : tree_(&map), path_(std::move(path)), origin_(map.origin) {
  if (map.kind != Kind::kMap) {
    fail(map.origin, path_.empty() ? "YAML" : path_, "expected a map, got " + describe(map));
  }
}

Map::Map(std::string path, Origin origin)
    : tree_(nullptr), path_(std::move(path)), origin_(std::move(origin)) {}

Map Map::open(std::string_view key) {
  const Tree* value = take(key, Presence::kOptional);
  return value != nullptr ? Map(*value, path_of(key)) : Map(path_of(key), origin_);
}

const Tree* Map::take(std::string_view key, Presence presence) {
  allowed_.emplace_back(key);
  const Tree* value = tree_ != nullptr ? tree_->find(key) : nullptr;
  if (value == nullptr && presence == Presence::kRequired && !missing_) missing_ = path_of(key);
  return value;
}

void Map::renamed(std::string_view old_key, std::string_view new_key) const {
  if (const Tree* value = tree_ != nullptr ? tree_->find(old_key) : nullptr) {
    fail(value->origin, path_of(old_key), "renamed to " + std::string(new_key));
  }
}

std::string Map::path_of(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

Origin Map::where(std::string_view key) const {
  const Tree* value = tree_ != nullptr ? tree_->find(key) : nullptr;
  return value != nullptr ? value->origin : origin_;
}

void Map::done() const {
  if (tree_ != nullptr) {
    for (const Tree::Entry& entry : tree_->entries) {
      if (std::ranges::find(allowed_, entry.key) == allowed_.end()) {
        fail(entry.value.origin, path_of(entry.key), unknown_key_message(entry.key, allowed_));
      }
    }
  }
  if (missing_) fail(origin_, *missing_, "missing required key");
}

}  // namespace juggler::cfg
