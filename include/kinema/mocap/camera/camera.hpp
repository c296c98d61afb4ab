#pragma once
/// @file
/// The camera model of optical capture: pinhole intrinsics, lens distortion (Brown–Conrady as
/// OpenCV's k1 k2 p1 p2 k3, or OpenCV's equidistant fisheye), extrinsics and image size;
/// projection with analytic Jacobians, unprojection to rays, field of view and frustum.
///
/// Frames (docs/conventions.md): the camera frame is OpenCV's — +x right, +y down, +z forward
/// (along the optical axis) — and `cam_from_world` maps world points into it. Pixels: (u, v) with
/// the origin at the *centre* of the top-left pixel, u right, v down (OpenCV's convention), in
/// pixels. Normalised image coordinates (x, y) = (X/Z, Y/Z) of a camera-frame point (X, Y, Z);
/// distortion maps them to distorted (x_d, y_d), and then
///   u = fx x_d + skew y_d + cx,   v = fy y_d + cy.
#include <array>
#include <limits>
#include <string>
#include <variant>

#include <Eigen/Core>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"

namespace kinema::mocap {

/// Pinhole intrinsics in pixels: focal lengths fx, fy (their ratio is the aspect ratio), the
/// principal point (cx, cy) (the image centre for an ideal lens) and skew.
struct Intrinsics {
  double fx = 1.0;
  double fy = 1.0;
  double cx = 0.0;
  double cy = 0.0;
  double skew = 0.0;
};

/// Brown–Conrady radial and tangential distortion, OpenCV-compatible (its k1 k2 p1 p2 k3):
///   r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶,
///   x_d = x radial + 2 p1 x y + p2 (r² + 2x²),  y_d = y radial + p1 (r² + 2y²) + 2 p2 x y.
/// All zero: an ideal pinhole.
struct BrownConrady {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;
};

/// OpenCV's equidistant fisheye model (cv::fisheye): θ = atan(r), θ_d = θ (1 + k1 θ² + k2 θ⁴ +
/// k3 θ⁶ + k4 θ⁸), (x_d, y_d) = (θ_d / r) (x, y).
struct Fisheye {
  double k1 = 0.0;
  double k2 = 0.0;
  double k3 = 0.0;
  double k4 = 0.0;
};

/// A lens model: a closed set (std::variant: docs/architecture.md, "API shape").
using Distortion = std::variant<BrownConrady, Fisheye>;

/// One calibrated camera.
struct Camera {
  std::string name{};
  int width = 0;   ///< Image width in pixels.
  int height = 0;  ///< Image height in pixels.
  Intrinsics intrinsics{};
  Distortion distortion{BrownConrady{}};
  math::RigidTransform cam_from_world{};

  /// Fails with kInvalidArgument, saying which, when the image size is not positive, a focal
  /// length is not finite and positive, the principal point, skew or a distortion coefficient is
  /// not finite, or the rotation is not unit.
  [[nodiscard]] core::Result<void> validate() const;
};

/// cam_from_world of a camera at `eye` looking at `target` (world frame, metres), its image "up"
/// (−y) as close as possible to the world direction `up`. Degenerate input (eye on target, up
/// along the view) falls back to any perpendicular, never NaN.
[[nodiscard]] math::RigidTransform look_at(const math::Vec3& eye, const math::Vec3& target,
                                           const math::Vec3& up) noexcept;

/// The camera centre in the world frame (metres): cam_from_world⁻¹ applied to the origin.
[[nodiscard]] math::Vec3 center_in_world(const Camera& camera) noexcept;

/// Distorts normalised coordinates. `jacobian`, when given, receives ∂(x_d, y_d)/∂(x, y).
[[nodiscard]] math::Vec2 distort(const Distortion& distortion, const math::Vec2& normalized,
                                 Eigen::Matrix2d* jacobian = nullptr) noexcept;

/// Inverse of `distort`: Newton's method on the 2×2 Jacobian (Brown–Conrady) or on θ_d(θ)
/// (fisheye), from the distorted point itself. `converged` is false (and `normalized` the last
/// iterate) when the residual did not fall below 1e-14 within 50 iterations — outside the region
/// where the lens model is invertible.
struct Undistorted {
  math::Vec2 normalized = math::Vec2::Zero();
  bool converged = false;
};
[[nodiscard]] Undistorted undistort(const Distortion& distortion,
                                    const math::Vec2& distorted) noexcept;

/// The undistorted normalised coordinates (x, y) = (X/Z, Y/Z) of the camera-frame ray through a
/// pixel: the intrinsics inverted (y_d = (v − cy) / fy, x_d = (u − cx − skew y_d) / fx), then
/// `undistort`. The one pixel → normalised conversion of kinema (unproject, DLT triangulation,
/// epipolar matching and wand detection use it). `converged` as undistort's; false for a
/// non-finite pixel. O(1), no allocation.
[[nodiscard]] Undistorted normalized_from_pixel(const Camera& camera,
                                                const math::Vec2& pixel) noexcept;

/// A projected point: the pixel, and whether the point lies in front of the camera (Z > 0; the
/// pixel is meaningless but finite otherwise).
struct Projection {
  math::Vec2 pixel = math::Vec2::Zero();
  bool in_front = false;
};

/// Projects a world point (metres). Jacobians, when given: ∂pixel/∂point_in_world (2×3), and
/// ∂pixel/∂pose (2×6) for the perturbation cam_from_world ← (exp(ω), δt) · cam_from_world, columns
/// [ω (radians, camera frame), δt (metres)]. O(1), no allocation; for Z ≤ 0 the Jacobians are zero.
[[nodiscard]] Projection project(const Camera& camera, const math::Vec3& point_in_world,
                                 Eigen::Matrix<double, 2, 3>* d_pixel_d_point = nullptr,
                                 Eigen::Matrix<double, 2, 6>* d_pixel_d_pose = nullptr) noexcept;

/// The ray through a pixel, in the world frame: from the camera centre along a unit direction.
/// `converged` reports the undistortion (see `undistort`).
struct Ray {
  math::Vec3 origin_in_world = math::Vec3::Zero();
  math::Vec3 direction_in_world = math::Vec3::UnitZ();
  bool converged = false;
};
[[nodiscard]] Ray unproject(const Camera& camera, const math::Vec2& pixel) noexcept;

/// Angles of view in radians between the rays through opposite image edges (through the
/// principal point's row and column) and opposite corners, distortion included.
struct FieldOfView {
  double horizontal = 0.0;
  double vertical = 0.0;
  double diagonal = 0.0;
};
[[nodiscard]] FieldOfView field_of_view(const Camera& camera) noexcept;

/// A half-space n · p + offset ≥ 0 (unit n, world frame).
struct HalfSpace {
  math::Vec3 normal = math::Vec3::UnitZ();
  double offset = 0.0;
};

/// The four side planes of the viewing pyramid through the camera centre and the rays of the
/// image corners (−½, −½) … (width − ½, height − ½) — the pixel edges — inward-facing. With
/// distortion the true image border is curved; these planes join its corners.
[[nodiscard]] std::array<HalfSpace, 4> frustum(const Camera& camera) noexcept;

/// True when the world point is in front of the camera, inside the frustum's side planes and at a
/// depth Z in [near, far] (metres).
[[nodiscard]] bool in_frustum(const Camera& camera, const math::Vec3& point_in_world,
                              double near = 0.0,
                              double far = std::numeric_limits<double>::infinity()) noexcept;

}  // namespace kinema::mocap
