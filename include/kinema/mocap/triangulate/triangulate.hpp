#pragma once
/// @file
/// Position reconstruction from several calibrated cameras (the lecture's chapter): the midpoint of
/// the common perpendicular of two rays, its N-ray least-squares generalisation, the linear DLT
/// over N views, nonlinear refinement of the reprojection error, and robust selection of the
/// cameras (greedy or RANSAC, never all subsets). World frame, metres; pixels as in
/// mocap/camera/camera.hpp.
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/observation.hpp"

namespace kinema::mocap {

/// The closest points of two rays o_a + s d_a and o_b + t d_b: the lecture's midpoint of their
/// common perpendicular. `parallel` when the rays' directions are within `parallel_angle` of each
/// other (then nothing else is meaningful: the point would be at infinity or anywhere on a line).
struct RayPair {
  math::Vec3 midpoint = math::Vec3::Zero();
  double gap_m = 0.0;  ///< Length of the common perpendicular (metres): 0 when the rays meet.
  double s = 0.0;      ///< Parameter along ray a (metres from its origin, unit directions).
  double t = 0.0;      ///< Parameter along ray b.
  bool parallel = false;
};
[[nodiscard]] RayPair closest_points(const Ray& a, const Ray& b,
                                     double parallel_angle = 1e-6) noexcept;

enum class TriangulationMethod {
  kMidpoint,   ///< Least-squares point nearest all rays (two rays: the common perpendicular's
               ///< midpoint).
  kDlt,        ///< Linear DLT on undistorted normalised coordinates (Hartley & Zisserman §12.2).
  kNonlinear,  ///< DLT, then Gauss–Newton on the weighted reprojection error in pixels.
};

/// A method's name as the command line and files spell it: "midpoint", "dlt", "nonlinear".
[[nodiscard]] std::string_view to_string(TriangulationMethod method) noexcept;
/// The method spelled `name` (as to_string writes it). kInvalidArgument naming the three otherwise.
[[nodiscard]] core::Result<TriangulationMethod> parse_triangulation_method(std::string_view name);

enum class TriangulationStatus {
  kOk,
  kTooFewCameras,  ///< Fewer than `min_cameras` usable observations (after rejection).
  kParallelRays,   ///< The rays are (near) parallel: no well-defined intersection.
  kBehindCamera,   ///< The solution lies behind a camera that sees it.
};

struct TriangulationOptions {
  TriangulationMethod method = TriangulationMethod::kNonlinear;
  int min_cameras = 2;
  /// Observations whose reprojection error exceeds this (pixels) are dropped, worst first,
  /// re-triangulating after each, while at least min_cameras remain (greedy).
  double max_reprojection_px = std::numeric_limits<double>::infinity();
  /// Observations with a weight below this are ignored.
  double min_weight = 0.0;
  /// Instead of the greedy loop: RANSAC over camera pairs (seeded) with the reprojection threshold
  /// as the inlier test, then a final fit on the largest consensus set.
  bool ransac = false;
  int ransac_trials = 64;
  std::uint64_t seed = 1;
  /// Rays closer than this angle (radians) count as parallel.
  double parallel_angle_rad = 1e-6;
  /// 1-σ pixel noise for the covariance.
  double pixel_sigma_px = 1.0;

  /// Fails with kInvalidArgument, naming the field, when min_cameras < 2, max_reprojection_px is
  /// not positive (infinity is allowed: no rejection), min_weight is negative or not finite,
  /// ransac_trials < 1, parallel_angle_rad is negative or not finite, or pixel_sigma_px is not
  /// positive and finite.
  [[nodiscard]] core::Result<void> validate() const;
};

struct TriangulatedPoint {
  math::Vec3 point_in_world = math::Vec3::Zero();
  TriangulationStatus status = TriangulationStatus::kTooFewCameras;
  std::vector<int> used;                ///< Indices into the observations that were kept.
  std::vector<double> reprojection_px;  ///< Per kept observation, pixels.
  double mean_reprojection_px = 0.0;
  /// Covariance of the point (m²): pixel_sigma_px² (JᵀWJ)⁻¹ of the reprojection model at the
  /// solution; zero when not kOk.
  math::Mat3 covariance = math::Mat3::Zero();
  [[nodiscard]] int cameras_used() const noexcept { return static_cast<int>(used.size()); }
};

/// Triangulates one point from its observations (mocap/camera/observation.hpp; their `camera`
/// indexes `rig`, their marker label is ignored) in the cameras `rig` (preconditions,
/// KINEMA_ASSERT: every observation's camera index is in range). Never NaN: a failure is a status.
/// Cost: O(N) for the midpoint, an SVD of 2N × 4 for DLT, a few 3×3 solves for the refinement.
[[nodiscard]] TriangulatedPoint triangulate(std::span<const Camera> rig,
                                            std::span<const Observation> observations,
                                            const TriangulationOptions& options = {});

/// The 3 × 4 projection matrix K [R | t] of a camera (pinhole part: distortion is not in it).
[[nodiscard]] Eigen::Matrix<double, 3, 4> projection_matrix(const Camera& camera) noexcept;

/// Linear triangulation for batch work, on pinhole views or pixels already undistorted: the
/// inhomogeneous DLT — X minimising Σ ‖A_i [X; 1]‖² with the two rows A_i = [u P_i,3 − P_i,1;
/// v P_i,3 − P_i,2] of each view — solved by 3 × 3 normal equations, then once more with each
/// view's rows divided by its depth at the first solution (so that the residuals are pixel errors,
/// as the reprojection error weighs them). O(N), no allocation: 0.18 µs for 8 views
/// (docs/PERFORMANCE.md). `ok` is false for fewer than 2 views, a singular system (parallel rays)
/// or a point behind a view; the point is then zero.
struct LinearTriangulation {
  math::Vec3 point_in_world = math::Vec3::Zero();
  bool ok = false;
};
[[nodiscard]] LinearTriangulation triangulate_linear(
    std::span<const Eigen::Matrix<double, 3, 4>> projections,
    std::span<const math::Vec2> pixels) noexcept;

}  // namespace kinema::mocap
