#pragma once
/// @file
/// Virtual capture rigs: cameras placed around a capture volume the way studios mount them — on a
/// ring at a given height and radius, or along the ceiling's edges from the corners — each with
/// its resolution, lens, frame rate and exposure. World frame: Z up, metres (docs/conventions.md).

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap {

/// One capture camera's sensor and lens.
struct CameraSpec {
  int width = 1280;
  int height = 1024;
  double horizontal_fov = 1.0471975511965976;  ///< Radians (60°); fx = (width / 2) / tan(fov / 2).
  double fps = 120.0;                          ///< Frames per second.
  double exposure_s = 0.001;                   ///< Shutter time (seconds): motion blur.
  /// Per-camera manufacturing spread applied by the layouts (seeded): focal length ±focal_spread
  /// (relative), principal point ±principal_spread_px, radial k1 in [k1_min, k1_max]. Zero spreads
  /// give identical ideal cameras.
  double focal_spread = 0.01;
  double principal_spread_px = 4.0;
  double k1_min = -0.06;
  double k1_max = -0.02;

  /// Fails with kInvalidArgument, saying which, for a non-positive image size, a field of view
  /// outside (0, 3.1) rad, a rate that is not positive or an exposure that is negative (or either
  /// not finite), or spreads that are negative or not finite (focal spread below 50 %).
  [[nodiscard]] core::Result<void> validate() const;
};

/// The intrinsics a lens's data sheet gives: fx = fy from the field of view, the principal point at
/// the image centre, no distortion — what a calibration starts from.
[[nodiscard]] Camera nominal_camera(const CameraSpec& spec);

/// Where the cameras go.
struct RingLayout {
  int cameras = 8;
  double radius_m = 4.5;  ///< Horizontal distance from the volume's vertical axis.
  double height_m = 2.4;  ///< Mounting height; alternate cameras are `height_step_m` higher.
  double height_step_m = 0.3;
  math::Vec3 target{0.0, 0.0, 1.0};  ///< Every camera looks at this point (volume centre).
};

/// Cameras spread evenly along the edges of a rectangle at ceiling height, starting at its corners
/// (4 cameras: the corners; 8: corners and edge midpoints), aimed at the target.
struct CeilingLayout {
  int cameras = 4;
  double half_length_m = 3.5;  ///< Half the room's extent along x.
  double half_width_m = 3.0;   ///< Half the room's extent along y.
  double height_m = 2.8;
  math::Vec3 target{0.0, 0.0, 0.8};
};

/// A ring of cameras named cam1…camN, spread by `seed` (see CameraSpec). Fails with
/// kInvalidArgument for fewer than 2 cameras or a non-positive radius, height or image size.
[[nodiscard]] core::Result<std::vector<Camera>> ring_rig(const RingLayout& layout,
                                                         const CameraSpec& spec,
                                                         std::uint64_t seed = 1);
/// Ceiling-mounted cameras; errors as ring_rig.
[[nodiscard]] core::Result<std::vector<Camera>> ceiling_rig(const CeilingLayout& layout,
                                                            const CameraSpec& spec,
                                                            std::uint64_t seed = 1);

/// The rig a calibration starts from: for every camera of `rig`, its lens's data sheet
/// (nominal_camera of `spec` at the camera's image size), named after it, no pose. With
/// `keep_focal_lengths` the focal lengths are the rig's own and the principal point the image
/// centre (a rig file: its lenses are not the spec's field of view).
[[nodiscard]] std::vector<Camera> nominal_rig(std::span<const Camera> rig, const CameraSpec& spec,
                                              bool keep_focal_lengths = false);

/// A capture camera's pose in a viewer's convention — a path camera's frame (docs/conventions.md:
/// +z the view, +y up), which io's glTF cameras take: world_from_camera of the OpenCV frame turned
/// by π about its z axis.
[[nodiscard]] math::RigidTransform world_from_viewer_camera(const Camera& camera) noexcept;

/// The vertical angle of view of the pinhole (radians): 2 atan(height / (2 fy)), distortion
/// ignored — a viewer's camera.
[[nodiscard]] double pinhole_vertical_fov(const Camera& camera) noexcept;

/// A layout from its command-line spelling: "ring:N", "ring:N:RADIUS:HEIGHT" (metres) or
/// "corners:N" / "ceiling:N". Fails with kInvalidArgument, quoting the text, otherwise.
[[nodiscard]] core::Result<std::vector<Camera>> rig_from_text(std::string_view text,
                                                              const CameraSpec& spec,
                                                              std::uint64_t seed = 1);

}  // namespace kinema::mocap
