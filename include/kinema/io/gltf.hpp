#pragma once
/// @file
/// glTF 2.0 export of a motion (and optional animated cameras), written with tinygltf: `.gltf` with
/// a `.bin` beside it, or one binary `.glb`.
///
/// What is written: one node per joint (sites included) in the skeleton's hierarchy, each with its
/// rest local transform; one skin over all joint nodes with inverse bind matrices of the rest pose;
/// a visible figure — a box along each bone (parent origin → child origin, width a tenth of the
/// bone, at least 1 % of the figure's height) skinned rigidly to the parent joint — so any viewer
/// shows a figure; one animation whose samplers drive every articulated joint's translation and
/// rotation at the motion's frame times; cameras as nodes with a perspective camera and their own
/// animation channels. glTF is Y-up and in metres: give lengths in metres (scale the motion first)
/// and say which way the motion's up axis points; a Z-up motion is put under a root node turning
/// +Z to +Y. Accessors are float32 (glTF's type), so values round to ~1e-7 relative.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/io/path_json.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::io {

/// Animation sampler interpolation (glTF's three).
enum class GltfInterpolation : std::uint8_t {
  kLinear,       ///< LINEAR: lerp of translations, slerp of rotations (what viewers do).
  kStep,         ///< STEP: hold each key.
  kCubicSpline,  ///< CUBICSPLINE: Hermite with central-difference tangents (per second).
};

/// Which axis is up in the motion being written.
enum class GltfSourceUp : std::uint8_t { kY, kZ };

/// glTF's sampler names: "LINEAR", "STEP", "CUBICSPLINE".
[[nodiscard]] std::string_view to_string(GltfInterpolation interpolation) noexcept;
/// The inverse of to_string(GltfInterpolation); fails with kParse listing the names.
[[nodiscard]] core::Result<GltfInterpolation> parse_gltf_interpolation(std::string_view name);
/// "y", "z".
[[nodiscard]] std::string_view to_string(GltfSourceUp up) noexcept;
/// The inverse of to_string(GltfSourceUp); fails with kParse listing the names.
[[nodiscard]] core::Result<GltfSourceUp> parse_gltf_source_up(std::string_view name);

/// An animated perspective camera, e.g. frames sampled from a path::CameraRig.
struct GltfCamera {
  std::string name = "camera";
  double yfov = 0.8;  ///< Vertical field of view, radians.
  double aspect_ratio = 16.0 / 9.0;
  double znear = 0.01;          ///< Metres.
  double zfar = 1000.0;         ///< Metres (> znear).
  std::vector<double> times{};  ///< Seconds, strictly increasing.
  /// world_from_camera per time in kinema's camera convention (+z forward, +y up; docs/path.md);
  /// converted here to glTF's (looks along −z).
  std::vector<math::RigidTransform> world_from_camera{};
};

/// A camera flying a path file (docs/path-format.md): its frames sampled every `frame_time` seconds
/// over the file's duration (at least two keys), in the path's world. Fails with the path's error
/// when sampling fails, or kInvalidArgument for a non-positive frame time.
[[nodiscard]] core::Result<GltfCamera> camera_from_path(const PathSpec& spec, double frame_time,
                                                        std::string name = "camera");

/// Options for glTF export.
struct GltfWriteOptions {
  bool binary = false;  ///< .glb (one file) instead of .gltf + .bin.
  GltfInterpolation interpolation = GltfInterpolation::kLinear;
  GltfSourceUp up = GltfSourceUp::kY;
  bool figure = true;  ///< Write the skinned box figure.
  std::vector<GltfCamera> cameras{};
};

/// The bytes of an export: `main` is the .glb, or the .gltf JSON whose buffer refers to
/// `bin_name`; `bin` is the .bin (empty for .glb).
struct GltfBytes {
  std::string main;
  std::string bin;
};

/// Builds the glTF document. `bin_name` is the .bin file name the JSON refers to (ignored for glb).
/// Fails with kInvalidArgument when a camera's times and transforms differ in count, its times do
/// not increase or its fields are not finite and positive.
[[nodiscard]] core::Result<GltfBytes> format_gltf(const skeleton::Motion& motion,
                                                  const GltfWriteOptions& options = {},
                                                  const std::string& bin_name = "scene.bin");
/// Writes `file` (.gltf with `<stem>.bin` beside it, or .glb when options.binary), each file
/// atomically.
[[nodiscard]] core::Result<void> write_gltf(const std::filesystem::path& file,
                                            const skeleton::Motion& motion,
                                            const GltfWriteOptions& options = {});

}  // namespace kinema::io
