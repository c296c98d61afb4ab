#pragma once
/// @file
/// OpenSim's text tables, .sto (storage) and .mot (motion): a header of lines ending with
/// `endheader` — the table's name on the first line when it is not a `key=value` line, then
/// `key=value` lines (`version`, `nRows`, `nColumns`, `inDegrees`, …) and free text — then a
/// line of column labels (usually `time` first) and one row of numbers per line, separated by
/// tabs or spaces. OpenSim's IK writes coordinates as .mot with `inDegrees=yes`: rotational
/// coordinates in degrees, translational ones in metres. Older files (OpenSim 1.x/2.x) write
/// `datacolumns N` / `datarows N` instead of nColumns / nRows; both are checked when present.
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"

namespace kinema::io {

/// A table read from a .sto or .mot file.
struct StoTable {
  std::string name{};  ///< The first header line when it is not key=value (e.g. "Coordinates").
  /// The key=value header lines, in file order (keys as written).
  std::vector<std::pair<std::string, std::string>> header{};
  bool in_degrees = false;            ///< `inDegrees=yes` (absent: no).
  std::vector<std::string> labels{};  ///< Column labels, the time column included.
  std::vector<double> values{};       ///< Row-major: rows() × labels.size() numbers.

  [[nodiscard]] std::size_t rows() const noexcept {
    return labels.empty() ? 0 : values.size() / labels.size();
  }
  /// The number at `row`, `column`. Precondition: in range.
  [[nodiscard]] double at(std::size_t row, std::size_t column) const {
    return values[row * labels.size() + column];
  }
  /// The index of the column labelled `label`, if any. O(columns).
  [[nodiscard]] std::optional<std::size_t> column(std::string_view label) const noexcept;
  /// The value of header key `key` (as written), if present.
  [[nodiscard]] std::optional<std::string_view> header_value(std::string_view key) const noexcept;
};

/// Parses .sto/.mot text. Accepts CRLF, tabs or spaces, blank lines after the data, "nan"/"NaN".
/// Fails with kParse at `name`:line(:column), one sentence: no `endheader` line, no label line,
/// two columns with one label, a field that is not a number, a row with more or fewer fields than
/// labels, nRows / nColumns (or datarows / datacolumns) that disagree with the data, an
/// `inDegrees` that is neither yes nor no.
[[nodiscard]] core::Result<StoTable> parse_sto(std::string_view text,
                                               std::string_view name = "<sto>");
/// Reads and parses a .sto or .mot file.
[[nodiscard]] core::Result<StoTable> read_sto(const std::filesystem::path& file);

/// How format_sto writes numbers.
struct StoWriteOptions {
  int decimals = 8;  ///< Digits after the decimal point (0–17), as OpenSim writes 8.
};

/// Formats a table as OpenSim writes one: the name line (`table.name`, "table" when empty),
/// `version=1`, `nRows`, `nColumns` and `inDegrees` from the table itself, the other header lines
/// as they are, `endheader`, the tab-separated labels and rows. parse_sto reads it back to the
/// written precision. Fails with kInvalidArgument for no labels, values that are not whole rows,
/// a label or header line with a tab or newline, a header key equal to "endheader", or decimals
/// outside 0–17.
[[nodiscard]] core::Result<std::string> format_sto(const StoTable& table,
                                                   const StoWriteOptions& options = {});
/// Writes a .sto/.mot file atomically (see format_sto).
[[nodiscard]] core::Result<void> write_sto(const std::filesystem::path& file, const StoTable& table,
                                           const StoWriteOptions& options = {});

}  // namespace kinema::io
