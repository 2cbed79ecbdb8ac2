// Where the data files are: never a path baked in at build time (config.hpp gives the rule).
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>

#include "juggler/cfg/config.hpp"

namespace juggler::cfg {
namespace {

namespace fs = std::filesystem;

bool is_directory(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec);
}

}  // namespace

std::string executable_dir() {
  std::array<char, 4096> buf{};
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return "";
  return fs::path(std::string(buf.data(), static_cast<std::size_t>(n))).parent_path().string();
}

std::string data_dir_beside(const std::string& exe_dir) {
  return (fs::path(exe_dir) / ".." / "share" / "juggler").lexically_normal().string();
}

std::string resolve_data_dir(const std::string& configured) {
  if (!configured.empty()) {
    if (!is_directory(configured)) {
      fail({"--data-dir", 0}, "data_dir",
           "expected an existing directory, got " + configured + " (no such directory)");
    }
    return fs::path(configured).lexically_normal().string();
  }
  if (const char* env = std::getenv(kDataDirEnv); env != nullptr && *env != '\0') {
    if (!is_directory(env)) {
      fail({std::string("$") + kDataDirEnv, 0}, "data_dir",
           std::string("expected an existing directory, got ") + env + " (no such directory)");
    }
    return fs::path(env).lexically_normal().string();
  }
  const std::string exe_dir = executable_dir();
  if (exe_dir.empty()) return "";
  const std::string beside = data_dir_beside(exe_dir);
  return is_directory(beside) ? beside : "";
}

}  // namespace juggler::cfg
