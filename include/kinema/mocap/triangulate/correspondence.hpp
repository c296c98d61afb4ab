#pragma once
/// @file
/// Unlabelled markers: per-camera 2-D blobs with no identities → 3-D points, as optical capture
/// systems reconstruct them, in named steps (src/mocap/triangulate/correspondence.cpp):
///  1. candidate pairs: for every pair of cameras, blobs paired along epipolar lines (symmetric
///     point-to-line distance in pixels, distortion removed), each pair triangulated, its depth in
///     range;
///  2. support: each candidate gathers the nearest blob of every other camera that reprojects
///     within the tolerance; candidates ranked most-supported first, then by error;
///  3. growing points: candidates accepted in that order, each blob used once, re-triangulated
///     from all their rays and their support chosen again around the refined point;
///  4. hand-over: a blob goes to the point that reprojects nearest it (two markers nearly merged
///     in one view);
///  5. recovery: a blob left over pairs with a spare ray of a point with rays to spare when that
///     ray fits the pair at least twice as well (an occluded marker's projection on another's
///     blob);
///  6. ghost rejection: points seen by fewer than `min_rays` cameras are ghosts (the phantom
///     intersections of rays of different markers) and are rejected and counted.
///
/// World frame, metres; pixels as in mocap/camera/camera.hpp. Cost: O(C² B²) candidate pairs for
/// C cameras of B blobs each, then O(candidates · C · B) support tests.
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {

struct CorrespondenceOptions {
  /// Largest epipolar distance (pixels, > 0) of a blob pair, and largest reprojection error
  /// (pixels, > 0) of a supporting blob.
  double max_epipolar_px = 2.0;
  double max_reprojection_px = 2.0;
  /// Fewest cameras a point must be seen by (≥ 2); points with fewer rays are rejected as ghosts.
  int min_rays = 3;
  /// Depth range in front of both cameras (metres; 0 ≤ min < max) for a candidate pair.
  double min_depth_m = 0.05;
  double max_depth_m = 100.0;
  /// Options of the final triangulation of each point (its method, weights, covariance).
  TriangulationOptions triangulation{};

  /// kInvalidArgument naming the first field out of its range above (the triangulation's
  /// included).
  [[nodiscard]] core::Result<void> validate() const;
};

/// One reconstructed unlabelled point.
struct MatchedPoint {
  TriangulatedPoint point{};  ///< Its triangulation; `point.used` indexes `blobs` below.
  std::vector<int> blobs;     ///< Indices into the input blobs, one per camera that saw it.
};

struct CorrespondenceResult {
  std::vector<MatchedPoint> points;
  std::vector<int> unmatched;  ///< Blobs in no accepted point.
  int ghosts_rejected = 0;     ///< Candidates left with fewer than min_rays rays.
};

/// Reconstructs the 3-D points behind unlabelled blobs: one frame's observations of every camera
/// (their marker labels are ignored; their weights weight the final triangulation). Preconditions
/// (KINEMA_ASSERT): every blob's camera index is in range, options.validate() succeeds.
/// Deterministic: ties break by blob order.
[[nodiscard]] CorrespondenceResult match_unlabelled(std::span<const Camera> rig,
                                                    std::span<const Observation> blobs,
                                                    const CorrespondenceOptions& options = {});

}  // namespace kinema::mocap
