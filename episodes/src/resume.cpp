#include "juggler/episodes/resume.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "juggler/cfg/tree.hpp"
#include "juggler/common/files.hpp"
#include "juggler/episodes/draws.hpp"
#include "juggler/episodes/pool.hpp"

namespace juggler::episodes {
namespace {

namespace fs = std::filesystem;
using cfg::Tree;

}  // namespace

std::string digest(const std::string& text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[24];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

// The tree as text: kinds, keys and values, not where they came from.
void tree_text(const Tree& t, std::string& out) {
  switch (t.kind) {
    case Tree::Kind::kNull: out += "~"; break;
    case Tree::Kind::kScalar:
      out += (t.quoted ? "s" : "v") + std::to_string(t.text.size()) + ":" + t.text;
      break;
    case Tree::Kind::kList:
      out += "[";
      for (const Tree& item : t.items) {
        tree_text(item, out);
        out += ",";
      }
      out += "]";
      break;
    case Tree::Kind::kMap:
      out += "{";
      for (const Tree::Entry& e : t.entries) {
        out += std::to_string(e.key.size()) + ":" + e.key + "=";
        tree_text(e.value, out);
        out += ",";
      }
      out += "}";
      break;
  }
}

}  // namespace

std::string config_digest(const std::string& config_file) {
  std::string text;
  tree_text(cfg::load_with_base(config_file), text);
  return digest(text);
}

void write_resume_key(const std::string& dir, const std::string& key) {
  common::write_text(dir + "/resume.key", key);
}

void check_resume_key(const std::string& program, const std::string& dir, const std::string& key) {
  const std::string file = dir + "/resume.key";
  if (!fs::exists(file)) {
    throw cfg::ConfigError(program + ": --resume " + dir + ": nothing to resume there (no " + file +
                           "; a run writes it when it starts)");
  }
  std::map<std::string, std::string> there;
  std::istringstream in(common::read_text(file));
  for (std::string line; std::getline(in, line);) {
    const std::size_t eq = line.find('=');
    if (eq != std::string::npos) there[line.substr(0, eq)] = line.substr(eq + 1);
  }
  std::istringstream here(key);
  for (std::string line; std::getline(here, line);) {
    const std::size_t eq = line.find('=');
    const std::string name = line.substr(0, eq),
                      value = eq == std::string::npos ? "" : line.substr(eq + 1);
    const auto it = there.find(name);
    if (it == there.end() || it->second != value) {
      throw cfg::ConfigError(program + ": --resume " + dir + ": written with " +
                             (it == there.end() ? "no " + name : name + "=" + it->second) +
                             ", this command has " + name + "=" + value +
                             " (resume with the command that wrote it, or --out a new directory)");
    }
  }
}

std::string resume_command(int argc, char** argv, const std::string& out_dir) {
  std::vector<std::string> words{self_exe(), argv[0]};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" || a == "--resume") {
      ++i;
    } else if (a.rfind("--out=", 0) != 0 && a.rfind("--resume=", 0) != 0) {
      words.push_back(a);
    }
  }
  words.insert(words.end(), {"--resume", out_dir});
  return shell_line(words);
}

}  // namespace juggler::episodes
