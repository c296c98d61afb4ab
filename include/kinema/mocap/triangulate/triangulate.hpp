#pragma once
/// @file
/// Position reconstruction from several calibrated cameras (the lecture's chapter): the midpoint of
/// the common perpendicular of two rays, its N-ray least-squares generalisation, the linear DLT
/// over N views, nonlinear refinement of the reprojection error, and robust selection of the
/// cameras (greedy or RANSAC, never all subsets). World frame, metres; pixels as in
/// mocap/camera/camera.hpp.
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/camera/ransac.hpp"

namespace kinema::mocap {

/// The closest points of two rays o_a + s d_a and o_b + t d_b: the lecture's midpoint of their
/// common perpendicular. `parallel` when the rays' directions are within `parallel_angle_rad` of
/// each other (then nothing else is meaningful: the point would be at infinity or anywhere on a
/// line).
struct RayPair {
  math::Vec3 midpoint = math::Vec3::Zero();  ///< World frame, metres.
  double gap_m = 0.0;  ///< Length of the common perpendicular (metres): 0 when the rays meet.
  double s = 0.0;      ///< Parameter along ray a (metres from its origin, unit directions).
  double t = 0.0;      ///< Parameter along ray b.
  bool parallel = false;
};
[[nodiscard]] RayPair closest_points(const Ray& a, const Ray& b,
                                     double parallel_angle_rad = 1e-6) noexcept;

enum class TriangulationMethod {
  kMidpoint,   ///< Least-squares point nearest all rays (two rays: the common perpendicular's
               ///< midpoint).
  kDlt,        ///< Linear DLT on undistorted normalised coordinates (Hartley & Zisserman §12.2).
  kNonlinear,  ///< DLT, then Gauss–Newton on the weighted reprojection error in pixels.
};

/// "midpoint", "dlt" or "nonlinear" (the names files and the command line use).
[[nodiscard]] std::string_view to_string(TriangulationMethod method) noexcept;
/// The method of that name (to_string's); a kParse error listing the names otherwise.
[[nodiscard]] core::Result<TriangulationMethod> parse_triangulation_method(std::string_view name);

enum class TriangulationStatus {
  kOk,
  kTooFewCameras,  ///< Fewer than `min_cameras` usable observations (after rejection).
  kParallelRays,   ///< The rays are (near) parallel: no well-defined intersection.
  kBehindCamera,   ///< The solution lies behind a camera that sees it.
};

/// "ok", "too_few_cameras", "parallel_rays" or "behind_camera".
[[nodiscard]] std::string_view to_string(TriangulationStatus status) noexcept;
/// The status of that name (to_string's); a kParse error listing the names otherwise.
[[nodiscard]] core::Result<TriangulationStatus> parse_triangulation_status(std::string_view name);

/// How triangulate chooses the observations it keeps when some disagree (a ghost, a swapped
/// marker). Neither searches all camera subsets (Pose2Sim's search stalls at 16 cameras).
enum class RobustSelection {
  /// Fit all, then drop the worst observation while any reprojects further than
  /// max_reprojection_px, fitting again after each.
  kGreedy,
  /// First the largest consensus of a seeded RANSAC over pairs of cameras (inlier: reprojection
  /// error ≤ ransac.threshold_px), then the greedy loop on it.
  kRansac,
};

/// "greedy" or "ransac".
[[nodiscard]] std::string_view to_string(RobustSelection selection) noexcept;
/// The selection of that name (to_string's); a kParse error listing the names otherwise.
[[nodiscard]] core::Result<RobustSelection> parse_robust_selection(std::string_view name);

struct TriangulationOptions {
  TriangulationMethod method = TriangulationMethod::kNonlinear;
  int min_cameras = 2;  ///< Fewest distinct cameras a point needs (≥ 2).
  /// Observations whose reprojection error exceeds this (pixels, > 0; infinite: none) are
  /// dropped, worst first, re-triangulating after each, while at least min_cameras remain.
  double max_reprojection_px = std::numeric_limits<double>::infinity();
  /// Observations with a weight below this (finite, ≥ 0) are ignored.
  double min_weight = 0.0;
  RobustSelection selection = RobustSelection::kGreedy;
  /// The RANSAC of RobustSelection::kRansac: trials (camera pairs drawn), the inlier threshold
  /// (reprojection error, pixels) and the seed.
  RansacOptions ransac{.trials = 64, .threshold_px = 2.0, .seed = 1};
  /// Rays closer than this angle (radians, in [0, π/2)) count as parallel.
  double parallel_angle_rad = 1e-6;
  /// 1-σ pixel noise for the covariance (pixels, finite, ≥ 0).
  double pixel_sigma_px = 1.0;

  /// kInvalidArgument naming the first field out of its range above (the RANSAC options only
  /// with RobustSelection::kRansac).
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
/// indexes `rig`, their marker label is ignored) in the cameras `rig`. Preconditions
/// (KINEMA_ASSERT): every observation's camera index is in range, options.validate() succeeds.
/// Never NaN: a failure is a status. Cost: O(N) for the midpoint, an SVD of 2N × 4 for DLT, a few
/// 3×3 solves for the refinement; RANSAC adds `ransac.trials` two-view fits of O(N) each.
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
