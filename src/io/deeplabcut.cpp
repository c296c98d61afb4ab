// DeepLabCut's CSV output: header rows scorer[, individuals], bodyparts, coords, then one row per
// frame of x, y[, likelihood] per bodypart; one file per camera.
#include "kinema/io/deeplabcut.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "directory.hpp"
#include "json_reader.hpp"  // KINEMA_GET
#include "text_lines.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;

struct Cell {
  std::string text;
  std::int64_t column = 1;  // 1-based byte column of the cell's first character
};

struct Row {
  std::vector<Cell> cells;
  std::int64_t line = 0;  // 1-based
};

// Comma-separated cells; a cell may be double-quoted ("" inside is one quote). Spaces around a
// cell are dropped. nullopt for an unterminated quote.
std::optional<std::vector<Cell>> split_cells(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t i = 0;
  for (;;) {
    Cell cell{.text = {}, .column = static_cast<std::int64_t>(i) + 1};
    while (i < line.size() && line[i] == ' ') ++i;
    if (i < line.size() && line[i] == '"') {
      for (++i;; ++i) {
        if (i >= line.size()) return std::nullopt;
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            cell.text += '"';
            ++i;
            continue;
          }
          ++i;
          break;
        }
        cell.text += line[i];
      }
      while (i < line.size() && line[i] != ',') ++i;  // text after the closing quote: ignored
    } else {
      const std::size_t end = std::min(line.find(',', i), line.size());
      cell.text = std::string(line.substr(i, end - i));
      while (!cell.text.empty() && cell.text.back() == ' ') cell.text.pop_back();
      i = end;
    }
    cells.push_back(std::move(cell));
    if (i >= line.size()) break;
    ++i;  // the comma
  }
  return cells;
}

class CsvReader {
 public:
  CsvReader(std::string_view text, std::string_view name) : name_(name) {
    for (const auto& line : detail::split_lines(text)) lines_.emplace_back(line.text, line.number);
    // Trailing blank lines are not rows.
    while (!lines_.empty() && lines_.back().first.find_first_not_of(" \t") == std::string::npos)
      lines_.pop_back();
  }

  [[nodiscard]] core::Error fail(std::int64_t line, std::int64_t column,
                                 const std::string& message) const {
    return core::make_error(ErrorCode::kParse, message,
                            {.file = std::string(name_), .line = line, .column = column});
  }

  [[nodiscard]] std::size_t size() const noexcept { return lines_.size(); }
  [[nodiscard]] std::string_view name() const noexcept { return name_; }

  [[nodiscard]] core::Result<Row> row(std::size_t i) const {
    auto cells = split_cells(lines_[i].first);
    if (!cells) return fail(lines_[i].second, 0, "a double-quoted cell is not closed");
    return Row{.cells = std::move(*cells), .line = lines_[i].second};
  }

  [[nodiscard]] std::int64_t end_line() const noexcept {
    return lines_.empty() ? 1 : lines_.back().second;
  }

 private:
  std::string_view name_;
  std::vector<std::pair<std::string_view, std::int64_t>> lines_;
};

bool missing(std::string_view s) { return s.empty() || s == "nan" || s == "NaN" || s == "NAN"; }

// One bodypart of the chosen individual: its columns.
struct Bodypart {
  std::string name;
  std::size_t x = 0, y = 0;
  std::optional<std::size_t> likelihood;
};

// The header rows → the chosen individual's bodyparts and the cell count of every row.
struct Header {
  std::vector<Bodypart> bodyparts;
  std::size_t cells = 0;
  std::size_t rows = 0;  // header rows
};

core::Result<Header> read_header(const CsvReader& csv, const DeepLabCutReadOptions& options) {
  const char* usage =
      "a DeepLabCut CSV starts with the header rows scorer, bodyparts and coords (multi-animal: "
      "scorer, individuals, bodyparts, coords)";
  std::vector<Row> rows;
  for (std::size_t i = 0; i < std::min<std::size_t>(csv.size(), 4); ++i) {
    KINEMA_GET(r, csv.row(i));
    rows.push_back(std::move(*r));
    if (rows.back().cells.front().text == "coords") break;
  }
  const auto named = [&](std::size_t i, const char* what) {
    return i < rows.size() && rows[i].cells.front().text == what;
  };
  const bool multi = named(1, "individuals");
  const std::size_t parts_row = multi ? 2 : 1;
  if (!named(0, "scorer") || !named(parts_row, "bodyparts") || !named(parts_row + 1, "coords")) {
    const std::size_t bad =
        !named(0, "scorer") ? 0 : (!named(parts_row, "bodyparts") ? parts_row : parts_row + 1);
    return csv.fail(bad < rows.size() ? rows[bad].line : csv.end_line(), 1, usage);
  }
  const Row& coords = rows[parts_row + 1];
  Header out{.bodyparts = {}, .cells = coords.cells.size(), .rows = parts_row + 2};
  for (std::size_t h = 0; h < out.rows; ++h)
    if (rows[h].cells.size() != out.cells)
      return csv.fail(rows[h].line, 1,
                      fmt::format("the header rows differ in length: {} cells, the coords row {}",
                                  rows[h].cells.size(), out.cells));
  std::size_t first = 1;
  while (first < out.cells && coords.cells[first].text != "x") ++first;
  if (first == out.cells) return csv.fail(coords.line, 1, "the coords row names no x column");
  // Columns grouped by (individual, bodypart): x, y[, likelihood] each.
  std::vector<std::string> individuals;
  std::vector<std::pair<std::string, std::string>> seen;
  for (std::size_t c = first; c < out.cells;) {
    const std::string who = multi ? rows[1].cells[c].text : std::string();
    const std::string& part = rows[parts_row].cells[c].text;
    if (part.empty())
      return csv.fail(rows[parts_row].line, rows[parts_row].cells[c].column,
                      "a bodypart name is empty");
    if (std::find(seen.begin(), seen.end(), std::pair(who, part)) != seen.end())
      return csv.fail(rows[parts_row].line, rows[parts_row].cells[c].column,
                      fmt::format("bodypart '{}' is listed twice", part));
    seen.emplace_back(who, part);
    auto individual = std::find(individuals.begin(), individuals.end(), who);
    if (individual == individuals.end()) individual = individuals.insert(individual, who);
    const auto index = static_cast<int>(individual - individuals.begin());
    const bool has_y = c + 1 < out.cells && coords.cells[c + 1].text == "y" &&
                       rows[parts_row].cells[c + 1].text == part &&
                       (!multi || rows[1].cells[c + 1].text == who);
    if (coords.cells[c].text != "x" || !has_y)
      return csv.fail(coords.line, coords.cells[c].column,
                      fmt::format("bodypart '{}' has coords other than x, y[, likelihood]", part));
    Bodypart b{.name = part, .x = c, .y = c + 1, .likelihood = std::nullopt};
    c += 2;
    if (c < out.cells && coords.cells[c].text == "likelihood" &&
        rows[parts_row].cells[c].text == part)
      b.likelihood = c++;
    if (index == options.individual) out.bodyparts.push_back(std::move(b));
  }
  if (static_cast<std::size_t>(options.individual) >= individuals.size())
    return core::invalid_argument(
        fmt::format("the file has {} individual(s); individual {} was asked for",
                    individuals.size(), options.individual),
        {.file = std::string(csv.name()), .line = rows[multi ? 1 : 0].line});
  return out;
}

core::Result<std::optional<double>> cell_number(const CsvReader& csv, const Row& row,
                                                std::size_t c) {
  const Cell& cell = row.cells[c];
  if (missing(cell.text)) return std::optional<double>();
  double v = 0.0;
  const char* begin = cell.text.data();
  const char* end = begin + cell.text.size();
  const auto r = fast_float::from_chars(begin, end, v);
  if (r.ec != std::errc{} || r.ptr != end)
    return csv.fail(row.line, cell.column, fmt::format("'{}' is not a number", cell.text));
  if (std::isnan(v)) return std::optional<double>();
  if (!std::isfinite(v)) return csv.fail(row.line, cell.column, "the number is not finite");
  return std::optional<double>(v);
}

}  // namespace

core::Result<void> DeepLabCutReadOptions::validate() const {
  if (individual < 0)
    return core::invalid_argument(
        fmt::format("DeepLabCut options: individual {} must be ≥ 0", individual));
  return core::ok();
}

core::Result<mocap::TakeObservations> parse_deeplabcut_csv(std::string_view text,
                                                           std::string_view camera,
                                                           std::string_view name,
                                                           const DeepLabCutReadOptions& options) {
  KINEMA_TRY(options.validate());
  const CsvReader csv(text, name);
  KINEMA_GET(header, read_header(csv, options));
  mocap::TakeObservations out;
  out.cameras = {std::string(camera)};
  for (const Bodypart& b : header->bodyparts) out.markers.push_back(b.name);
  for (std::size_t i = header->rows; i < csv.size(); ++i) {
    KINEMA_GET(row, csv.row(i));
    if (row->cells.size() != header->cells)
      return csv.fail(
          row->line, 1,
          fmt::format("a row has {} cells; the header has {}", row->cells.size(), header->cells));
    mocap::ObservationFrame frame;
    for (std::size_t m = 0; m < header->bodyparts.size(); ++m) {
      const Bodypart& b = header->bodyparts[m];
      KINEMA_GET(x, cell_number(csv, *row, b.x));
      KINEMA_GET(y, cell_number(csv, *row, b.y));
      double weight = 1.0;
      if (b.likelihood) {
        KINEMA_GET(l, cell_number(csv, *row, *b.likelihood));
        if (*l && **l < 0.0)
          return csv.fail(row->line, row->cells[*b.likelihood].column,
                          "a likelihood must not be negative");
        if (!*l) continue;  // no likelihood: not detected
        weight = **l;
      }
      if (!*x || !*y) continue;
      frame.push_back({.camera = 0,
                       .pixel = math::Vec2(**x, **y),
                       .weight = weight,
                       .marker = static_cast<int>(m)});
    }
    out.frames.push_back(std::move(frame));
  }
  return out;
}

bool is_deeplabcut_directory(const std::filesystem::path& directory) {
  const auto files = detail::sorted_files(directory, ".csv");
  return files && !files->empty();
}

core::Result<mocap::TakeObservations> read_deeplabcut_directory(
    const std::filesystem::path& directory, const DeepLabCutReadOptions& options) {
  KINEMA_TRY(options.validate());
  KINEMA_GET(files, detail::sorted_files(directory, ".csv"));
  if (files->empty())
    return detail::io_error(directory, "no .csv files (DeepLabCut writes one per camera)");
  mocap::TakeObservations out;
  for (const auto& file : *files) {
    KINEMA_GET(text, core::read_file(file));
    KINEMA_GET(one, parse_deeplabcut_csv(*text, file.stem().string(), file.string(), options));
    const core::SourceLocation at{.file = file.string()};
    if (out.cameras.empty()) {
      out.markers = one->markers;
      out.frames.resize(one->frames.size());
    }
    // This file's marker index → the first file's (matched by name).
    std::vector<int> marker_of;
    for (const std::string& m : one->markers) {
      const auto it = std::find(out.markers.begin(), out.markers.end(), m);
      if (it == out.markers.end() || one->markers.size() != out.markers.size())
        return core::invalid_argument(
            fmt::format("its bodyparts differ from those of camera '{}' ({} of them)",
                        out.cameras.front(), out.markers.size()),
            at);
      marker_of.push_back(static_cast<int>(it - out.markers.begin()));
    }
    if (one->frames.size() != out.frames.size())
      return core::invalid_argument(
          fmt::format("camera '{}' has {} frames, camera '{}' has {}", one->cameras.front(),
                      one->frames.size(), out.cameras.front(), out.frames.size()),
          at);
    const auto c = static_cast<int>(out.cameras.size());
    out.cameras.push_back(one->cameras.front());
    for (std::size_t f = 0; f < one->frames.size(); ++f) {
      mocap::ObservationFrame points = one->frames[f];
      for (mocap::Observation& p : points) {
        p.camera = c;
        p.marker = marker_of[static_cast<std::size_t>(p.marker)];
      }
      std::sort(points.begin(), points.end(),
                [](const auto& a, const auto& b) { return a.marker < b.marker; });
      out.frames[f].insert(out.frames[f].end(), points.begin(), points.end());
    }
  }
  return out;
}

}  // namespace kinema::io
