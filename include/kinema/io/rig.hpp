#pragma once
/// @file
/// Camera rig files: the calibrated cameras of one capture (mocap::Rig, mocap/camera/rig.hpp), all
/// in one world frame, in one file.
///
/// Three formats (docs/mocap.md, "Rig files"):
/// - kinema's JSON (read and written): every field of mocap::Camera, quaternions [w, x, y, z];
/// - the OpenCV-style TOML of Pose2Sim and anipose (read and written): one table per camera with
///   `name`, `size` = [width, height], `matrix` (K, 3×3), `distortions` (k1 k2 p1 p2 [k3], or k1–k4
///   with `fisheye = true`), `rotation` (Rodrigues vector of cam_from_world) and `translation`
///   (cam_from_world); a `[metadata]` table is skipped;
/// - OpenCV's FileStorage YAML calibration output (read): `camera_matrix` /
/// `distortion_coefficients`
///   / `image_width` / `image_height` as written by OpenCV's calibration sample (also `K`/`D`,
///   `cameraMatrix`/`distCoeffs`), or a stereo pair `M1 D1 M2 D2` with optional `R T` (the second
///   camera's cam_from_first).
///
/// Units: metres and radians inside. TOML and YAML files carry no unit: their translations are
/// multiplied by `RigReadOptions::length_unit_m` (Pose2Sim writes metres, anipose usually the
/// board's millimetres), and written in metres.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/rig.hpp"

namespace kinema::io {

enum class RigFormat {
  kJson,        ///< .json
  kToml,        ///< .toml
  kOpenCvYaml,  ///< .yml, .yaml (read only)
};

/// The format named by a file's extension (case-insensitive); kInvalidArgument for any other.
[[nodiscard]] core::Result<RigFormat> rig_format_of(const std::filesystem::path& file);

struct RigReadOptions {
  /// Metres per translation unit in TOML and YAML files (1 for Pose2Sim, 0.001 for millimetres).
  double length_unit_m = 1.0;

  /// Fails with kInvalidArgument when length_unit_m is not positive and finite.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Parses kinema's rig JSON. Fails with kParse at `name`:line:column (syntax, a missing or unknown
/// field, a wrong type) or kInvalidArgument naming the camera when mocap::Camera::validate fails
/// or two cameras share a name. An empty rig is an error.
[[nodiscard]] core::Result<mocap::Rig> parse_rig_json(std::string_view text,
                                                      std::string_view name = "<rig>");

/// Parses an OpenCV-style (Pose2Sim / anipose) TOML calibration. Fails like parse_rig_json, with
/// the TOML value's line and column.
[[nodiscard]] core::Result<mocap::Rig> parse_rig_toml(std::string_view text,
                                                      std::string_view name = "<rig>",
                                                      const RigReadOptions& options = {});

/// Parses OpenCV FileStorage YAML (see the file comment). Fails like parse_rig_json; a file
/// without a camera matrix (kParse) or with a model other than 4, 5 distortion coefficients
/// (kUnsupported: OpenCV's rational and thin-prism terms) is refused.
[[nodiscard]] core::Result<mocap::Rig> parse_rig_opencv_yaml(std::string_view text,
                                                             std::string_view name = "<rig>",
                                                             const RigReadOptions& options = {});

/// Reads a rig file in the format its extension names.
[[nodiscard]] core::Result<mocap::Rig> read_rig(const std::filesystem::path& file,
                                                const RigReadOptions& options = {});

/// kinema's rig JSON. Fails (kInvalidArgument) when mocap::Rig::validate does.
[[nodiscard]] core::Result<std::string> format_rig_json(const mocap::Rig& rig);
/// Pose2Sim-style TOML, metres, numbers to 17 significant digits; a Brown–Conrady camera writes
/// 4 distortions when k3 = 0 (Pose2Sim's form), else 5; skew goes into K[0][1] (OpenCV's
/// projectPoints ignores it). Fails (kInvalidArgument) when mocap::Rig::validate does.
[[nodiscard]] core::Result<std::string> format_rig_toml(const mocap::Rig& rig);
/// Writes JSON or TOML (by extension) atomically; YAML is refused (kUnsupported).
[[nodiscard]] core::Result<void> write_rig(const std::filesystem::path& file,
                                           const mocap::Rig& rig);

}  // namespace kinema::io
