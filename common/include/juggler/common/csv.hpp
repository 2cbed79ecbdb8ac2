#pragma once
// CSV as the programs of app/ write and read it (the campaign's episodes.csv, the telemetry a
// replay reads): one writer of a field, one splitter of a line (RFC 4180 quoting).
#include <string>
#include <string_view>
#include <vector>

namespace juggler::common {

/// `s` as one CSV field: as it is, or quoted (quotes doubled) when it holds a comma, a quote or a
/// newline.
[[nodiscard]] std::string csv_field(std::string_view s);

/// The fields of one CSV line into `out` (reused): quoted fields unquoted; a trailing CR (a file
/// with CRLF line ends) dropped.
void split_csv_line(std::string_view line, std::vector<std::string>& out);
[[nodiscard]] std::vector<std::string> split_csv_line(std::string_view line);

/// A field as a number: NaN when it is empty or not a number as a whole.
[[nodiscard]] double csv_number(const std::string& field);

}  // namespace juggler::common
