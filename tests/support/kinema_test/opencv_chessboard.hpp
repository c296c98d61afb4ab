#pragma once
// OpenCV 4.6's left-camera chessboard results in
// ../shared/data/calibration/opencv_chessboard_stereo: the corners it detected and its
// calibrateCamera runs. Read by the camera, calibration and CLI tests.

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <optional>

#include <nlohmann/json.hpp>

#include "kinema/math/types.hpp"

namespace kinema::test {

struct OpenCvChessboard {
  static constexpr int kColumns = 9;        ///< Inner corners per row.
  static constexpr int kRows = 6;           ///< Inner corners per column.
  static constexpr double kSquare = 0.025;  ///< Square size (m).
  nlohmann::json left;     ///< results["cameras"]["left"]: image_size, images_used, runs.
  nlohmann::json corners;  ///< corners_px: image name → [[u, v], …] in row-major board order.

  /// Corner i of the board in the board frame (m): row-major, z = 0.
  [[nodiscard]] static math::Vec3 board_point(std::size_t i) {
    return {kSquare * static_cast<double>(i % kColumns),
            kSquare * static_cast<double>(i / kColumns), 0.0};
  }
};

/// Reads both reference files; nullopt if either is missing.
inline std::optional<OpenCvChessboard> load_opencv_chessboard(
    const std::filesystem::path& shared_data) {
  const auto dir = shared_data / "calibration/opencv_chessboard_stereo/reference";
  std::ifstream results_file(dir / "opencv-4.6.0_calibration_results.left.dev.json");
  std::ifstream corners_file(dir / "opencv-4.6.0_detected_corners.left.dev.json");
  if (!results_file || !corners_file) return std::nullopt;
  OpenCvChessboard out;
  out.left = nlohmann::json::parse(results_file)["cameras"]["left"];
  out.corners = nlohmann::json::parse(corners_file)["corners_px"];
  return out;
}

}  // namespace kinema::test
