#pragma once
/// @file
/// The inputs of `kinema mocap calibrate`, as JSON (docs/mocap.md, "Calibration inputs"):
///
/// Known points (one camera):
///   {"camera": "cam_01", "width": 1280, "height": 1024,
///    "points": [{"world": [x, y, z], "pixel": [u, v]}, …]}            (metres, pixels)
///
/// Planar views (one camera, one board):
///   {"camera": "left", "width": 640, "height": 480,
///    "board": {"columns": 9, "rows": 6, "square": 0.025}   — inner corners, row-major from the
///             first corner: x = (i mod columns) · square, y = (i div columns) · square, z = 0;
///     or    {"points": [[x, y, z], …]}                      — any planar layout (z = 0),
///    "views": [{"name": "left01.jpg", "pixels": [[u, v], …]}, …]}   — one pixel per board point
///
/// L-frame (the world frame of a wand calibration):
///   {"markers_in_world": [[x, y, z], …], "observations": "lframe.json"}
///   — the L-frame's markers in the world frame it defines (metres), and an unlabelled
///   observation file (io/observations.hpp) of it standing still, relative to this file.
///
/// "camera" is optional (default "camera").
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::io {

struct KnownPointsInput {
  std::string camera = "camera";
  int width = 0;
  int height = 0;
  std::vector<math::Vec3> world{};   ///< Metres.
  std::vector<math::Vec2> pixels{};  ///< Same order.
};

struct PlanarViewsInput {
  struct View {
    std::string name{};
    std::vector<math::Vec2> pixels{};
  };
  std::string camera = "camera";
  int width = 0;
  int height = 0;
  std::vector<math::Vec3> board{};  ///< Board points, metres, z = 0.
  std::vector<View> views{};
};

struct LFrameInput {
  std::vector<math::Vec3> markers_in_world{};
  std::filesystem::path observations{};  ///< Resolved against the L-frame file's directory.
};

/// Parses known-point correspondences. Fails with kParse at `name`:line:column: syntax, a missing
/// or unknown field, a non-positive or fractional image size, a point that is not finite.
[[nodiscard]] core::Result<KnownPointsInput> parse_known_points_json(
    std::string_view text, std::string_view name = "<points>");
[[nodiscard]] core::Result<KnownPointsInput> read_known_points_json(
    const std::filesystem::path& file);

/// Parses planar views. Fails like parse_known_points_json, and when a view's pixel count differs
/// from the board's point count, a board point has z ≠ 0, or the board size is not 2 × 2 or more.
[[nodiscard]] core::Result<PlanarViewsInput> parse_planar_views_json(
    std::string_view text, std::string_view name = "<views>");
[[nodiscard]] core::Result<PlanarViewsInput> read_planar_views_json(
    const std::filesystem::path& file);

/// Parses an L-frame file; `name`'s directory resolves the observation path. Fails with kParse
/// (file:line:column) for a missing or unknown field, fewer than 3 or more than 8 markers, a
/// marker that is not finite.
[[nodiscard]] core::Result<LFrameInput> parse_lframe_json(std::string_view text,
                                                          std::string_view name = "<lframe>");
[[nodiscard]] core::Result<LFrameInput> read_lframe_json(const std::filesystem::path& file);
/// An L-frame file: the markers and the observation path as given (relative to the file's
/// directory). Fails with kInvalidArgument for what parse_lframe_json refuses.
[[nodiscard]] core::Result<std::string> format_lframe_json(const LFrameInput& lframe);
/// Writes format_lframe_json atomically.
[[nodiscard]] core::Result<void> write_lframe_json(const std::filesystem::path& file,
                                                   const LFrameInput& lframe);

}  // namespace kinema::io
