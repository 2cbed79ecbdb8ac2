#pragma once
// Whole files, as the programs' tools read and write them (not the loop's telemetry).
#include <string>

namespace juggler::common {

/// Whole-file read and write; throw std::runtime_error naming the file.
[[nodiscard]] std::string read_text(const std::string& file);
void write_text(const std::string& file, const std::string& text);

}  // namespace juggler::common
