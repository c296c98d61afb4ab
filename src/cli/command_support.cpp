#include "command_support.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>

#include "kinema/cli/app.hpp"
#include "kinema/io/bvh.hpp"
#include "kinema/io/marker_set_json.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::cli::detail {
namespace {

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

// The whole of `s` as a number of type T, or nothing.
template <class T>
std::optional<T> whole(std::string_view s) {
  T v{};
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

int fail(const CommandContext& context, std::string_view who, std::string_view message) {
  context.err << who << message << '\n';
  return kExitUsage;
}

int fail(const CommandContext& context, std::string_view who, const core::Error& error) {
  return fail(context, who, error.to_string());
}

core::Result<std::vector<double>> parse_number_list(std::string_view text) {
  std::vector<double> out;
  std::size_t index = 0;
  while (true) {
    const std::size_t comma = text.find(',');
    const std::string_view item = trimmed(text.substr(0, comma));
    const auto v = whole<double>(item);
    if (!v || !std::isfinite(*v))
      return core::invalid_argument(
          fmt::format("entry {} ('{}') is not a finite number", index + 1, item));
    out.push_back(*v);
    ++index;
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return out;
}

core::Result<std::vector<double>> parse_numbers(std::string_view text, std::size_t count,
                                                std::string_view usage) {
  auto v = parse_number_list(text);
  if (!v || v->size() != count)
    return core::invalid_argument(fmt::format("{}, got '{}'", usage, text));
  return v;
}

core::Result<math::Vec3> parse_point(std::string_view text, std::string_view usage) {
  auto v = parse_numbers(text, 3, usage);
  if (!v) return v.error();
  return math::Vec3((*v)[0], (*v)[1], (*v)[2]);
}

core::Result<std::pair<int, int>> parse_resolution(std::string_view text, std::string_view flag,
                                                   int min_side, int max_side) {
  const std::size_t x = text.find('x');
  const int width = whole<int>(text.substr(0, x)).value_or(0);
  const int height = x == std::string_view::npos ? 0 : whole<int>(text.substr(x + 1)).value_or(0);
  if (width < min_side || height < min_side || width > max_side || height > max_side)
    return core::invalid_argument(
        fmt::format("{} must be WIDTHxHEIGHT in pixels (e.g. 1280x1024), not '{}'", flag, text));
  return std::pair(width, height);
}

core::Result<std::pair<std::size_t, std::size_t>> parse_frame_range(std::string_view text,
                                                                    std::size_t count,
                                                                    std::string_view flag) {
  if (text.empty()) return std::pair<std::size_t, std::size_t>(0, count);
  const std::size_t colon = text.find(':');
  const std::string_view a = text.substr(0, colon);
  const std::string_view b = colon == std::string_view::npos ? "" : text.substr(colon + 1);
  const auto first = a.empty() ? std::optional<std::size_t>(0) : whole<std::size_t>(a);
  const auto last = b.empty() ? std::optional<std::size_t>(count) : whole<std::size_t>(b);
  if (colon == std::string_view::npos || !first || !last || *last <= *first || *last > count)
    return core::invalid_argument(
        fmt::format("{} must be A:B, frames A (included) to B (excluded) of the {} in the motion, "
                    "not '{}'",
                    flag, count, text));
  return std::pair(*first, *last);
}

std::string lower_extension(std::string_view path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.rfind('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) return "";
  std::string ext(path.substr(dot));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

core::Result<skeleton::MarkerSet> marker_set_of(const std::string& name_or_file) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(name_or_file, ec))
    return io::read_marker_set_json(name_or_file);
  return skeleton::builtin_marker_set(name_or_file);
}

core::Result<void> parse_floor_option(const std::string& text, mocap::SolveOptions& options) {
  if (text == "auto") {
    options.floor = mocap::SolveOptions::Floor::kAuto;
    return {};
  }
  if (text == "none") {
    options.floor = mocap::SolveOptions::Floor::kNone;
    return {};
  }
  char* end = nullptr;
  const double height = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(height)) {
    return core::invalid_argument(
        fmt::format("--floor must be auto, none or a height in metres, not '{}'", text));
  }
  options.floor = mocap::SolveOptions::Floor::kHeight;
  options.floor_height_m = height;
  return {};
}

core::Result<FigureFile> read_figure(const std::string& file, const std::string& unit,
                                     std::string_view option) {
  auto motion = io::read_bvh(file);
  if (!motion) return motion.error();
  double scale = 0.0;
  if (unit == "m") {
    scale = 1.0;
  } else if (unit == "cm") {
    scale = 0.01;
  } else if (unit == "mm") {
    scale = 0.001;
  } else if (unit == "in") {
    scale = 0.0254;
  } else if (unit == "cmu") {
    scale = 0.0254 / 0.45;
  } else if (unit == "auto") {
    const auto joints =
        skeleton::joint_positions(motion->skeleton, skeleton::rest_pose(motion->skeleton));
    math::Vec3 lo = joints.front();
    math::Vec3 hi = joints.front();
    for (const auto& p : joints) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const double extent = (hi - lo).maxCoeff();
    for (const double u : {1.0, 0.01, 0.001, 0.0254 / 0.45, 0.0254}) {
      if (scale == 0.0 && extent * u >= 0.8 && extent * u <= 2.6) scale = u;
    }
    if (scale == 0.0) {
      return core::invalid_argument(fmt::format(
          "{}: no unit (m, cm, mm, cmu, in) makes the figure 0.8–2.6 m tall (its extent is "
          "{:.4g} file units): give {}",
          file, extent, option));
    }
  } else {
    return core::invalid_argument(
        fmt::format("{} must be auto, m, cm, mm, in or cmu, not '{}'", option, unit));
  }
  auto metres = skeleton::scale_lengths(*motion, scale);
  if (!metres) return metres.error();
  return FigureFile{std::move(*metres), scale};
}

}  // namespace kinema::cli::detail
