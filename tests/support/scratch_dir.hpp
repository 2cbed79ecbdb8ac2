#pragma once
// A fresh directory for the files one test writes, and a file written into it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace juggler::testing {

/// `<temp>/<folder>/<pid>/<Suite>.<Test>` of the running test, emptied and created.
inline std::filesystem::path scratch_dir(const std::string& folder) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder /
                                    std::to_string(::getpid()) /
                                    (std::string(test->test_suite_name()) + "." + test->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Writes `text` to `file`, creating its folder; returns the file's path.
inline std::string write(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::create_directories(file.parent_path());
  std::ofstream(file) << text;
  return file.string();
}

}  // namespace juggler::testing
