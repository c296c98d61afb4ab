#include "kinema/io/trc.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <utility>

#include "text_lines.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using Line = detail::TextLine;
using detail::split_lines;

// Tab-separated fields with their 1-based columns; trailing empty fields are kept.
struct Field {
  std::string_view text;
  std::int64_t column = 1;
};
std::vector<Field> split_fields(std::string_view line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = line.find('\t', start);
    std::string_view f =
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
    // Tolerate spaces around values.
    while (!f.empty() && f.front() == ' ') f.remove_prefix(1);
    while (!f.empty() && f.back() == ' ') f.remove_suffix(1);
    fields.push_back({f, static_cast<std::int64_t>(start) + 1});
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

bool blank(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c == ' ' || c == '\t'; });
}

std::optional<double> number(std::string_view s) {
  double v = 0.0;
  const auto result = fast_float::from_chars(s.data(), s.data() + s.size(), v);
  if (result.ec != std::errc{} || result.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

double trc_unit_scale(std::string_view units) noexcept {
  const std::string u = lower(units);
  if (u == "mm") return 1e-3;
  if (u == "cm") return 1e-2;
  if (u == "dm") return 1e-1;
  if (u == "m") return 1.0;
  if (u == "in") return 0.0254;
  if (u == "ft") return 0.3048;
  return 0.0;
}

namespace {

// The counts the header declares; the rows must agree with them.
struct TrcCounts {
  int frames = -1;
  int markers = -1;
};

// parse_trc's steps over the file's lines, each failing at the line and column it stops on.
class TrcReader {
 public:
  TrcReader(std::vector<Line> lines, std::string_view name)
      : lines_(std::move(lines)), name_(name) {}

  // Line 1: PathFileType 4 (X/Y/Z) name
  core::Result<void> path_file_type(TrcData& data) const {
    if (lines_.empty() || blank(lines_[0].text))
      return fail(1, 1, "the file is empty; a TRC file starts with 'PathFileType'");
    const auto f = split_fields(lines_[0].text);
    if (f[0].text != "PathFileType") {
      return fail(1, 1,
                  fmt::format("expected 'PathFileType' to start a TRC file, found '{}'",
                              f[0].text.substr(0, 40)));
    }
    if (f.size() >= 4) data.source_name = std::string(f[3].text);
    return core::ok();
  }

  // Lines 2–3: the header names and their values, matched by name.
  core::Result<TrcCounts> header(TrcData& data) const {
    if (lines_.size() < 3) {
      return fail(static_cast<std::int64_t>(lines_.size()) + 1, 1,
                  "the header ends early: expected the DataRate … names line and its values");
    }
    const auto keys = split_fields(lines_[1].text);
    const auto values = split_fields(lines_[2].text);
    TrcCounts counts;
    bool have_rate = false;
    bool have_units = false;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i].text.empty()) continue;
      if (i >= values.size() || values[i].text.empty()) {
        return fail(lines_[2].number,
                    i < values.size() ? values[i].column
                                      : static_cast<std::int64_t>(lines_[2].text.size()) + 1,
                    fmt::format("no value for header field '{}'", keys[i].text));
      }
      const std::string key(keys[i].text);
      const Field& value = values[i];
      if (key == "Units") {
        if (trc_unit_scale(value.text) == 0.0) {
          return fail(lines_[2].number, value.column,
                      fmt::format("unknown length unit '{}' (expected mm, cm, m, in or ft)",
                                  value.text.substr(0, 20)));
        }
        data.units = std::string(value.text);
        have_units = true;
        continue;
      }
      if (auto r = header_number(key, value, data, counts, have_rate); !r) return r.error();
    }
    if (!have_rate) return fail(lines_[1].number, 1, "the header has no DataRate");
    if (!have_units) return fail(lines_[1].number, 1, "the header has no Units");
    if (counts.markers < 0) return fail(lines_[1].number, 1, "the header has no NumMarkers");
    return counts;
  }

  // Line 4: Frame# Time name (tab tab) name …; line 5: the coordinate row (X1 Y1 Z1 …).
  core::Result<void> marker_names(TrcData& data, int declared, bool tolerant) const {
    if (lines_.size() < 5) {
      return fail(static_cast<std::int64_t>(lines_.size()) + 1, 1,
                  "the header ends early: expected the Frame# and X1 Y1 Z1 rows");
    }
    const auto names = split_fields(lines_[3].text);
    if (names.size() < 2 || names[0].text != "Frame#") {
      return fail(lines_[3].number, 1, "expected the 'Frame#  Time  <marker names>' row");
    }
    for (std::size_t i = 2; i < names.size(); ++i) {
      if (!names[i].text.empty()) data.trajectories.markers.emplace_back(names[i].text);
    }
    const std::size_t named = data.trajectories.markers.size();
    if (tolerant) {
      name_extra_columns(data, declared);
    } else if (static_cast<int>(named) != declared) {
      return fail(lines_[3].number, 1,
                  fmt::format("NumMarkers says {} but the name row has {} marker names (a "
                              "tolerant read takes such files)",
                              declared, named));
    }
    if (named > 0) {
      const auto axes = split_fields(lines_[4].text);
      if (axes.size() < 3 || axes[2].text != "X1") {
        return fail(lines_[4].number, 1,
                    "expected the coordinate row '  X1  Y1  Z1 …' under the marker names");
      }
    }
    return core::ok();
  }

  // Lines 6…: Frame# Time X1 Y1 Z1 …, lengths in the header's unit (→ metres); blank lines and
  // empty or NaN coordinates (a marker not seen) allowed.
  core::Result<void> rows(TrcData& data, int declared_frames) const {
    const std::size_t m = data.trajectories.markers.size();
    if (declared_frames > 0) {
      // At most one frame per remaining line, whatever NumFrames claims.
      const std::size_t frames = std::min(static_cast<std::size_t>(declared_frames),
                                          lines_.size() > 5 ? lines_.size() - 5 : 0);
      data.trajectories.times.reserve(frames);
      data.frame_numbers.reserve(frames);
      data.trajectories.positions.reserve(frames * m);
    }
    const double scale = trc_unit_scale(data.units);
    for (std::size_t li = 5; li < lines_.size(); ++li) {
      if (blank(lines_[li].text)) continue;
      if (auto r = row(lines_[li], scale, data); !r) return r.error();
    }
    return core::ok();
  }

 private:
  // The widest data row: how many markers' columns it carries (a partial x y z group counts),
  // and its line.
  std::pair<std::size_t, std::int64_t> widest_row() const {
    std::pair<std::size_t, std::int64_t> widest{0, 0};
    for (std::size_t li = 5; li < lines_.size(); ++li) {
      if (blank(lines_[li].text)) continue;
      const auto f = split_fields(lines_[li].text);
      std::size_t count = f.size();
      while (count > 2 && f[count - 1].text.empty()) --count;
      const std::size_t markers = count > 2 ? (count - 2 + 2) / 3 : 0;
      if (markers > widest.first) widest = {markers, lines_[li].number};
    }
    return widest;
  }

  // Tolerant reading: markers for the columns beyond the named ones (unnamed_<k>, k the column
  // group), and a warning whenever the header's count, the names and the columns disagree.
  void name_extra_columns(TrcData& data, int declared) const {
    auto& markers = data.trajectories.markers;
    const std::size_t named = markers.size();
    const auto [widest, widest_line] = widest_row();
    const std::size_t count = std::max(named, widest);
    if (count == named && static_cast<int>(named) == declared) return;
    const std::string where = fmt::format("{}:{}", name_, lines_[3].number);
    if (count == named) {
      data.warnings.push_back(fmt::format(
          "{}: NumMarkers says {} but the name row names {} markers and no data row carries more "
          "columns: read {} markers",
          where, declared, named, named));
      return;
    }
    std::set<std::string, std::less<>> taken(markers.begin(), markers.end());
    for (std::size_t k = named + 1; k <= count; ++k) {
      std::string candidate = fmt::format("unnamed_{}", k);
      for (int suffix = 2; taken.count(candidate) > 0; ++suffix)
        candidate = fmt::format("unnamed_{}_{}", k, suffix);
      taken.insert(candidate);
      markers.push_back(std::move(candidate));
    }
    data.warnings.push_back(fmt::format(
        "{}: NumMarkers says {}, the name row names {} markers and data rows (first at line {}) "
        "carry {} markers' columns: read {} markers, the {} without a name as {} … {}",
        where, declared, named, widest_line, widest, count, count - named, markers[named],
        markers.back()));
  }

  core::Error fail(std::int64_t line, std::int64_t column, std::string message) const {
    return core::parse_error(std::move(message),
                             core::SourceLocation{std::string(name_), line, column});
  }

  // A numeric header field: the rate, the counts and the original take's figures.
  core::Result<void> header_number(const std::string& key, const Field& value, TrcData& data,
                                   TrcCounts& counts, bool& have_rate) const {
    const auto v = number(value.text);
    if (!v || !std::isfinite(*v)) {
      return fail(lines_[2].number, value.column,
                  fmt::format("header field '{}' must be a number, got '{}'", key,
                              value.text.substr(0, 20)));
    }
    auto as_count = [&](int& out) -> bool {
      if (*v < 0 || *v > 1e9 || *v != std::floor(*v)) return false;
      out = static_cast<int>(*v);
      return true;
    };
    bool ok = true;
    if (key == "DataRate") {
      data.trajectories.frame_rate = *v;
      have_rate = true;
      ok = *v > 0.0;
    } else if (key == "CameraRate") {
      data.camera_rate = *v;
    } else if (key == "NumFrames") {
      ok = as_count(counts.frames);
    } else if (key == "NumMarkers") {
      ok = as_count(counts.markers);
    } else if (key == "OrigDataRate") {
      data.orig_data_rate = *v;
    } else if (key == "OrigDataStartFrame") {
      ok = as_count(data.orig_data_start_frame);
    } else if (key == "OrigNumFrames") {
      ok = as_count(data.orig_num_frames);
    }
    if (!ok) {
      return fail(lines_[2].number, value.column,
                  fmt::format("header field '{}' has an impossible value {}", key, *v));
    }
    return core::ok();
  }

  // One data row: its frame number, time and every marker's point (NaN where not seen).
  core::Result<void> row(const Line& line, double scale, TrcData& data) const {
    const std::size_t m = data.trajectories.markers.size();
    const std::size_t expected_fields = 2 + 3 * m;
    const auto f = split_fields(line.text);
    // Trailing empty fields beyond the expected count are tolerated; anything else is an error.
    std::size_t count = f.size();
    while (count > expected_fields && f[count - 1].text.empty()) --count;
    if (count > expected_fields) {
      return fail(
          line.number, f[expected_fields].column,
          fmt::format("a data row has {} fields, more than the {} of Frame#, Time and {} markers "
                      "(a tolerant read names the extra columns)",
                      count, expected_fields, m));
    }
    const auto frame = number(f[0].text);
    if (!frame || *frame != std::floor(*frame) || std::abs(*frame) > 1e9) {
      return fail(line.number, f[0].column,
                  fmt::format("the frame number '{}' is not an integer", f[0].text.substr(0, 20)));
    }
    const auto time = count > 1 ? number(f[1].text) : std::nullopt;
    if (!time || !std::isfinite(*time)) {
      return fail(line.number,
                  count > 1 ? f[1].column : static_cast<std::int64_t>(line.text.size()) + 1,
                  "the time field is missing or not a number");
    }
    data.frame_numbers.push_back(static_cast<int>(*frame));
    data.trajectories.times.push_back(*time);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t k = 0; k < m; ++k) {
      math::Vec3 p;
      bool missing = false;
      for (std::size_t c = 0; c < 3; ++c) {
        const std::size_t i = 2 + 3 * k + c;
        if (i >= count || f[i].text.empty() || lower(f[i].text) == "nan") {
          missing = true;
          continue;
        }
        const auto v = number(f[i].text);
        if (!v || !std::isfinite(*v)) {
          return fail(line.number, f[i].column,
                      fmt::format("marker '{}' has a value '{}' that is not a number",
                                  data.trajectories.markers[k], f[i].text.substr(0, 20)));
        }
        p[static_cast<Eigen::Index>(c)] = *v * scale;
      }
      data.trajectories.positions.push_back(missing ? math::Vec3::Constant(nan) : p);
    }
    return core::ok();
  }

  std::vector<Line> lines_;
  std::string_view name_;
};

}  // namespace

core::Result<TrcData> parse_trc(std::string_view text, std::string_view name,
                                const TrcReadOptions& options) {
  if (text.size() >= 3 && static_cast<unsigned char>(text[0]) == 0xEF &&
      static_cast<unsigned char>(text[1]) == 0xBB && static_cast<unsigned char>(text[2]) == 0xBF) {
    text.remove_prefix(3);  // a UTF-8 byte-order mark
  }
  const TrcReader reader(split_lines(text), name);
  TrcData data;
  KINEMA_TRY(reader.path_file_type(data));
  auto counts = reader.header(data);
  if (!counts) return counts.error();
  KINEMA_TRY(reader.marker_names(data, counts->markers, options.tolerant));
  KINEMA_TRY(reader.rows(data, counts->frames));
  return data;
}

core::Result<TrcData> read_trc(const std::filesystem::path& file, const TrcReadOptions& options) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_trc(*text, file.string(), options);
}

core::Result<std::string> format_trc(const TrcData& data, const TrcWriteOptions& options) {
  auto invalid = [](std::string message) { return core::invalid_argument(std::move(message)); };
  const double scale = trc_unit_scale(data.units);
  if (scale == 0.0) return invalid(fmt::format("unknown TRC unit '{}'", data.units));
  if (!(data.trajectories.frame_rate > 0.0) || !std::isfinite(data.trajectories.frame_rate))
    return invalid("the TRC data rate must be positive");
  if (options.decimals < 0 || options.decimals > 17)
    return invalid("TRC decimals must be between 0 and 17");
  const std::size_t m = data.trajectories.markers.size();
  if (data.frame_numbers.size() != data.trajectories.times.size() ||
      data.trajectories.positions.size() != data.trajectories.times.size() * m) {
    return invalid(
        "TRC arrays disagree: frame numbers, times and positions must cover the same frames");
  }
  for (const auto& name : data.trajectories.markers) {
    if (name.empty() || name.find_first_of("\t\r\n") != std::string::npos) {
      return invalid(fmt::format("marker name '{}' is empty or holds a tab or newline", name));
    }
  }
  const int d = options.decimals;
  std::string out;
  out.reserve(64 + data.trajectories.times.size() * (16 + m * 3 * static_cast<std::size_t>(d + 8)));
  out += fmt::format("PathFileType\t4\t(X/Y/Z)\t{}\n",
                     data.source_name.empty() ? "kinema" : data.source_name);
  out +=
      "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNu"
      "mFrames\n";
  // Rates as the common writers print them ("100.00") when two decimals hold them exactly, else
  // in the shortest form that reads back to the same double.
  auto rate = [](double r) {
    const std::string fixed = fmt::format("{:.2f}", r);
    return number(fixed) == r ? fixed : fmt::format("{}", r);
  };
  out += fmt::format(
      "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", rate(data.trajectories.frame_rate),
      rate(data.camera_rate > 0.0 ? data.camera_rate : data.trajectories.frame_rate),
      data.trajectories.times.size(), m, data.units,
      rate(data.orig_data_rate > 0.0 ? data.orig_data_rate : data.trajectories.frame_rate),
      data.orig_data_start_frame,
      data.orig_num_frames > 0 ? data.orig_num_frames
                               : static_cast<int>(data.trajectories.times.size()));
  out += "Frame#\tTime";
  for (const auto& name : data.trajectories.markers) out += fmt::format("\t{}\t\t", name);
  out += "\n\t";
  for (std::size_t k = 1; k <= m; ++k) out += fmt::format("\tX{0}\tY{0}\tZ{0}", k);
  out += "\n\n";
  const double inverse = 1.0 / scale;
  for (std::size_t f = 0; f < data.trajectories.times.size(); ++f) {
    out += fmt::format("{}\t{:.{}f}", data.frame_numbers[f], data.trajectories.times[f],
                       std::max(d, 5));
    for (std::size_t k = 0; k < m; ++k) {
      const math::Vec3& p = data.trajectories.positions[f * m + k];
      if (!p.allFinite()) {
        out += "\t\t\t";
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        const double v = p[c] * inverse;
        if (!std::isfinite(v)) {
          return invalid(fmt::format("marker '{}' at frame {} is too large for the unit {}",
                                     data.trajectories.markers[k], data.frame_numbers[f],
                                     data.units));
        }
        out += fmt::format("\t{:.{}f}", v, d);
      }
    }
    out += '\n';
  }
  return out;
}

core::Result<void> write_trc(const std::filesystem::path& file, const TrcData& data,
                             const TrcWriteOptions& options) {
  auto text = format_trc(data, options);
  if (!text) return text.error();
  return core::write_file_atomic(file, *text);
}

TrcData trc_of(mocap::MarkerTrajectories trajectories, std::string source_name) {
  TrcData data;
  const auto frames = trajectories.frame_count();
  data.camera_rate = trajectories.frame_rate;
  data.orig_data_rate = trajectories.frame_rate;
  data.orig_num_frames = static_cast<int>(frames);
  data.source_name = std::move(source_name);
  data.frame_numbers.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) data.frame_numbers[f] = static_cast<int>(f) + 1;
  data.trajectories = std::move(trajectories);
  return data;
}

core::Result<void> write_trc(const std::filesystem::path& file,
                             const mocap::MarkerTrajectories& trajectories,
                             const TrcWriteOptions& options) {
  KINEMA_TRY(trajectories.validate());
  return write_trc(file, trc_of(trajectories, file.filename().string()), options);
}

}  // namespace kinema::io
