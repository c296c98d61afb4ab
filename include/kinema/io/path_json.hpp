#pragma once
/// @file
/// The path JSON format (docs/path-format.md): a curve, a frame method (Frenet, rotation-minimising
/// or centre of interest), optional banking and a speed profile — what `kinema path frames` reads.
/// Errors name the JSON pointer, line and column, as the clip format's do.

#include <filesystem>
#include <optional>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/path/camera.hpp"
#include "kinema/path/frames.hpp"
#include "kinema/path/speed.hpp"

namespace kinema::io {

/// How a path file orients its frames (its "frames"/"method" field).
enum class FrameMethod { kFrenet, kRmf, kCoi };

/// The file's names: "frenet", "rmf", "coi".
[[nodiscard]] std::string_view to_string(FrameMethod method) noexcept;
/// The inverse of to_string(FrameMethod); fails with kParse listing the names.
[[nodiscard]] core::Result<FrameMethod> parse_frame_method(std::string_view name);

/// A parsed path file. The curve is built and its arc-length table made.
struct PathSpec {
  path::ArcLength path;
  FrameMethod method = FrameMethod::kRmf;
  path::FrenetOptions frenet{};
  path::RmfOptions rmf{};
  path::CameraOptions camera{};
  std::optional<path::BankingOptions> banking{};
  path::SpeedProfile speed = path::ConstantSpeed{};
  double duration = 1.0;  ///< Seconds the speed profile spans.
};

/// Parses path JSON. Fails with kParse (located) on syntax, unknown fields, wrong types and
/// shapes, and on curves, profiles or options the path module rejects.
[[nodiscard]] core::Result<PathSpec> parse_path_json(std::string_view text,
                                                     std::string_view file = "<path>");
/// Reads a path file (kIo when it cannot be read).
[[nodiscard]] core::Result<PathSpec> read_path_json(const std::filesystem::path& file);

/// The frames of a spec at n ≥ 2 times evenly spread over its duration (banking applied where
/// asked; speeds for banking from the profile).
[[nodiscard]] core::Result<std::vector<path::PathFrame>> sample_frames(const PathSpec& spec,
                                                                       std::size_t n);

/// The names of the set flags: "straight", "curvature_jump", "flip", "no_tangent",
/// "view_along_up", "coi_at_camera", "speed_limited".
[[nodiscard]] std::vector<std::string_view> frame_flag_names(std::uint32_t flags);

}  // namespace kinema::io
