#pragma once
/// @file
/// Camera calibration (the lecture's "recording a number of known points in space"):
/// - from known 3-D points: Hartley's normalised DLT for the 3 × 4 projection matrix, its RQ
///   decomposition into K, R, t, then Levenberg–Marquardt (Ceres) over intrinsics, distortion and
///   pose;
/// - from a planar target seen in several views (Zhang's method): a homography per view, the
///   closed-form intrinsics from the image of the absolute conic, each view's pose from its
///   homography, then one joint refinement of intrinsics, distortion and every pose — OpenCV's
///   calibrateCamera, with its flags.
///
/// Frames and units: world (or board) points in metres, pixels as in mocap/camera/camera.hpp, the
/// camera model Brown–Conrady (k1 k2 p1 p2 k3). RMS errors are OpenCV's: sqrt(Σ‖e‖² / n) over the
/// n points, in pixels. Standard deviations are OpenCV's too: sqrt of the diagonal of
/// σ² (JᵀJ)⁻¹ at the optimum with σ² = Σ‖e‖² / (2n − parameters).
///
/// Failures (`Result`): too few points or views, degenerate geometry (coplanar points for the DLT,
/// a view whose homography is singular, a board seen edge-on), or a refinement that leaves a
/// non-finite camera — kInvalidArgument or kNumerical with the reason.
#include <span>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap {

/// One known point and where it was seen.
struct PointCorrespondence {
  math::Vec3 point_in_world = math::Vec3::Zero();
  math::Vec2 pixel = math::Vec2::Zero();
};

/// Which intrinsic parameters the refinement may change (OpenCV's CALIB_* flags).
struct IntrinsicFlags {
  bool fix_aspect_ratio =
      false;  ///< fx / fy held at the initial ratio (1 without a guess): CALIB_FIX_ASPECT_RATIO.
  bool fix_principal_point =
      false;  ///< (cx, cy) held at the initial value (the image centre): CALIB_FIX_PRINCIPAL_POINT.
  bool zero_tangential = false;  ///< p1 = p2 = 0: CALIB_ZERO_TANGENT_DIST.
  bool fix_k1 = false;           ///< k1 held (0 without a guess): CALIB_FIX_K1.
  bool fix_k2 = false;           ///< CALIB_FIX_K2.
  bool fix_k3 = false;           ///< CALIB_FIX_K3.
  bool estimate_skew = false;    ///< Skew is 0 unless this is set (OpenCV never estimates it).
};

struct CalibrationOptions {
  IntrinsicFlags flags{};
  /// Start from `initial` (its intrinsics and distortion; OpenCV's CALIB_USE_INTRINSIC_GUESS)
  /// instead of the closed form. The image size is always the one given.
  bool use_initial = false;
  Camera initial{};
  int max_iterations = 200;  ///< Of the refinement (≥ 1).

  /// kInvalidArgument when max_iterations < 1, or (with use_initial) the initial camera's
  /// intrinsics or distortion are not valid (its image size is not used) or its lens is not
  /// Brown–Conrady.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Standard deviations of the intrinsic parameters (0 for a fixed one), in their units.
struct IntrinsicSigmas {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0, skew = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0, k3 = 0.0;
};

/// A calibrated camera from known points.
struct PointCalibration {
  Camera camera{};               ///< Intrinsics, distortion and cam_from_world.
  double rms_px = 0.0;           ///< After refinement.
  double initial_rms_px = 0.0;   ///< Of the linear (DLT) estimate, distortion 0.
  std::vector<double> error_px;  ///< Per correspondence, ‖e‖ in pixels.
  IntrinsicSigmas sigmas{};
  double sigma_rotation_rad = 0.0;   ///< RMS of the rotation-vector standard deviations.
  double sigma_translation_m = 0.0;  ///< RMS of the translation standard deviations.
  int iterations = 0;
  bool converged = false;
};

/// Calibrates one camera of image size width × height from at least 6 known, non-coplanar points
/// (the DLT's minimum; more give the refinement its redundancy: at least as many residuals as
/// free parameters are required). The camera is named `name`. Fails (kInvalidArgument) for a
/// non-positive image size or options that do not validate, and as projection_dlt and the
/// refinement do.
[[nodiscard]] core::Result<PointCalibration> calibrate_from_points(
    std::span<const PointCorrespondence> points, int width, int height,
    const CalibrationOptions& options = {}, std::string name = "camera");

/// The 3 × 4 projection matrix of the normalised DLT (Hartley & Zisserman alg. 7.1), scaled to
/// ‖P‖ = 1 with the points in front (positive depth). kNumerical for coplanar or collinear points.
[[nodiscard]] core::Result<Eigen::Matrix<double, 3, 4>> projection_dlt(
    std::span<const PointCorrespondence> points);

/// K, R, t of a finite projection matrix P ~ K [R | t] (RQ decomposition; K with positive
/// diagonal and K(2,2) = 1, R a rotation). kNumerical when the left 3 × 3 block is singular.
struct DecomposedProjection {
  Intrinsics intrinsics{};
  math::RigidTransform cam_from_world{};
};
[[nodiscard]] core::Result<DecomposedProjection> decompose_projection(
    const Eigen::Matrix<double, 3, 4>& projection);

/// One view of a planar target: the board's points (metres, board frame: z = 0 plane) and their
/// pixels, in the same order.
struct PlanarView {
  std::vector<math::Vec3> points_in_board{};
  std::vector<math::Vec2> pixels{};
};

/// A calibrated camera from planar views (Zhang).
struct PlanarCalibration {
  Camera camera{};                                   ///< cam_from_world is the identity.
  std::vector<math::RigidTransform> cam_from_board;  ///< Per view.
  std::vector<double> view_rms_px;                   ///< Per view.
  double rms_px = 0.0;
  IntrinsicSigmas sigmas{};
  int iterations = 0;
  bool converged = false;
};

/// The homography taking board (x, y) to pixels, H ~ K [r1 r2 t], by the normalised DLT over ≥ 4
/// points, refined by Gauss–Newton on the pixel error. kNumerical when the points are collinear.
[[nodiscard]] core::Result<math::Mat3> planar_homography(
    std::span<const math::Vec3> points_in_board, std::span<const math::Vec2> pixels);

/// Calibrates from ≥ 2 views (3 for a free principal point without fixed aspect, as Zhang needs)
/// of a planar target, each with ≥ 4 points whose z is 0 (|z| ≤ 1e-9 m), the same number of
/// pixels. The camera is named `name`.
[[nodiscard]] core::Result<PlanarCalibration> calibrate_planar(
    std::span<const PlanarView> views, int width, int height,
    const CalibrationOptions& options = {}, std::string name = "camera");

}  // namespace kinema::mocap
