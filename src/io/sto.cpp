#include "kinema/io/sto.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>

#include "text_lines.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

struct Field {
  std::string_view text;
  std::int64_t column;  // 1-based
};

// Fields separated by runs of tabs and spaces.
std::vector<Field> fields_of(std::string_view line) {
  std::vector<Field> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i >= line.size()) break;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    out.push_back({line.substr(start, i - start), static_cast<std::int64_t>(start) + 1});
  }
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool equal_nocase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::optional<double> number(std::string_view s) {
  double v = 0.0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = fast_float::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::optional<long long> integer(std::string_view s) {
  s = trim(s);
  long long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc{} || r.ptr != s.data() + s.size() || v < 0) return std::nullopt;
  return v;
}

}  // namespace

std::optional<std::size_t> StoTable::column(std::string_view label) const noexcept {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) return i;
  }
  return std::nullopt;
}

std::optional<std::string_view> StoTable::header_value(std::string_view key) const noexcept {
  for (const auto& [k, v] : header) {
    if (k == key) return std::string_view(v);
  }
  return std::nullopt;
}

core::Result<StoTable> parse_sto(std::string_view text, std::string_view name) {
  const auto lines = detail::split_lines(text);
  const auto at = [&](std::int64_t line, std::int64_t column = 0) {
    return core::SourceLocation{std::string(name), line, column, -1};
  };
  StoTable table;
  std::size_t i = 0;
  bool ended = false;
  // Declared counts: (value, line) for rows and columns.
  std::optional<std::pair<long long, std::int64_t>> declared_rows;
  std::optional<std::pair<long long, std::int64_t>> declared_columns;
  for (; i < lines.size(); ++i) {
    const std::string_view line = trim(lines[i].text);
    if (line == "endheader") {
      ended = true;
      ++i;
      break;
    }
    const std::size_t eq = line.find('=');
    std::string_view key;
    std::string_view value;
    if (eq != std::string_view::npos) {
      key = trim(line.substr(0, eq));
      value = trim(line.substr(eq + 1));
      table.header.emplace_back(std::string(key), std::string(value));
    } else {
      if (i == 0) table.name = std::string(line);
      // Old headers: "datacolumns 24", "datarows 73".
      const auto f = fields_of(line);
      if (f.size() == 2 && (f[0].text == "datacolumns" || f[0].text == "datarows")) {
        key = f[0].text == "datacolumns" ? "nColumns" : "nRows";
        value = f[1].text;
      }
    }
    if (key == "nRows" || key == "nColumns") {
      const auto n = integer(value);
      if (!n) {
        return core::parse_error(fmt::format("the header's {} is '{}', not a count", key, value),
                                 at(lines[i].number));
      }
      (key == "nRows" ? declared_rows : declared_columns) = std::pair{*n, lines[i].number};
    } else if (key == "inDegrees") {
      if (equal_nocase(value, "yes")) {
        table.in_degrees = true;
      } else if (equal_nocase(value, "no")) {
        table.in_degrees = false;
      } else {
        return core::parse_error(
            fmt::format("the header's inDegrees is '{}'; it must be yes or no", value),
            at(lines[i].number));
      }
    }
  }
  if (!ended) {
    return core::parse_error(
        "the header has no 'endheader' line (an OpenSim .sto/.mot table "
        "starts with a header that ends with one)",
        at(lines.empty() ? 1 : lines.back().number));
  }
  while (i < lines.size() && trim(lines[i].text).empty()) ++i;
  if (i >= lines.size())
    return core::parse_error("the table has no line of column labels after 'endheader'",
                             at(lines.empty() ? 1 : lines.back().number));
  {
    std::set<std::string_view> seen;
    for (const Field& f : fields_of(lines[i].text)) {
      if (!seen.insert(f.text).second) {
        return core::parse_error(fmt::format("two columns are labelled '{}'", f.text),
                                 at(lines[i].number, f.column));
      }
      table.labels.emplace_back(f.text);
    }
  }
  const std::int64_t label_line = lines[i].number;
  ++i;
  const std::size_t columns = table.labels.size();
  for (; i < lines.size(); ++i) {
    const auto f = fields_of(lines[i].text);
    if (f.empty()) continue;
    if (f.size() != columns) {
      return core::parse_error(
          fmt::format("this row has {} fields; the labels name {} columns", f.size(), columns),
          at(lines[i].number));
    }
    for (const Field& field : f) {
      const auto v = number(field.text);
      if (!v) {
        return core::parse_error(fmt::format("'{}' is not a number", field.text),
                                 at(lines[i].number, field.column));
      }
      table.values.push_back(*v);
    }
  }
  if (declared_columns && static_cast<std::size_t>(declared_columns->first) != columns) {
    return core::parse_error(fmt::format("the header announces {} columns; line {} labels {}",
                                         declared_columns->first, label_line, columns),
                             at(declared_columns->second));
  }
  if (declared_rows && static_cast<std::size_t>(declared_rows->first) != table.rows()) {
    return core::parse_error(fmt::format("the header announces {} rows; the table has {}",
                                         declared_rows->first, table.rows()),
                             at(declared_rows->second));
  }
  return table;
}

core::Result<StoTable> read_sto(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_sto(*text, file.string());
}

core::Result<std::string> format_sto(const StoTable& table, const StoWriteOptions& options) {
  if (options.decimals < 0 || options.decimals > 17)
    return core::invalid_argument(
        fmt::format("decimals must be 0 to 17, not {}", options.decimals));
  if (table.labels.empty()) return core::invalid_argument("a table needs column labels");
  if (table.values.size() % table.labels.size() != 0) {
    return core::invalid_argument(fmt::format("{} values do not fill rows of {} columns",
                                              table.values.size(), table.labels.size()));
  }
  const auto bad = [](std::string_view text) {
    return text.find_first_of("\t\r\n") != std::string_view::npos;
  };
  for (const std::string& l : table.labels) {
    if (l.empty() || bad(l) || l.find(' ') != std::string::npos)
      return core::invalid_argument(
          fmt::format("the label '{}' is empty or holds a tab, space "
                      "or newline",
                      l));
  }
  if (bad(table.name)) return core::invalid_argument("the table's name holds a tab or newline");
  std::string out = (table.name.empty() ? std::string("table") : table.name) + "\n";
  out += fmt::format("version=1\nnRows={}\nnColumns={}\ninDegrees={}\n", table.rows(),
                     table.labels.size(), table.in_degrees ? "yes" : "no");
  for (const auto& [key, value] : table.header) {
    if (key == "version" || key == "nRows" || key == "nColumns" || key == "inDegrees") continue;
    if (bad(key) || bad(value) || key == "endheader" || key.find('=') != std::string::npos) {
      return core::invalid_argument(
          fmt::format("the header line '{}={}' cannot be written", key, value));
    }
    out += fmt::format("{}={}\n", key, value);
  }
  out += "endheader\n";
  for (std::size_t c = 0; c < table.labels.size(); ++c) {
    if (c > 0) out += '\t';
    out += table.labels[c];
  }
  out += '\n';
  for (std::size_t r = 0; r < table.rows(); ++r) {
    for (std::size_t c = 0; c < table.labels.size(); ++c) {
      if (c > 0) out += '\t';
      const double v = table.at(r, c);
      out += std::isfinite(v) ? fmt::format("{:.{}f}", v, options.decimals) : std::string("NaN");
    }
    out += '\n';
  }
  return out;
}

core::Result<void> write_sto(const std::filesystem::path& file, const StoTable& table,
                             const StoWriteOptions& options) {
  auto text = format_sto(table, options);
  if (!text) return text.error();
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
