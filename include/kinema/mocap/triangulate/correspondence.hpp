#pragma once
/// @file
/// Unlabelled markers: per-camera 2-D blobs with no identities → 3-D points, as optical capture
/// systems reconstruct them. For every pair of cameras, blobs are paired along epipolar lines
/// (symmetric point-to-line distance in pixels, distortion removed) and each pair triangulated;
/// each candidate gathers the blobs of the other cameras that reproject near it; candidates are
/// accepted greedily, most-supported first, each blob used once; every accepted point is
/// re-triangulated from all its rays. Points seen by fewer than `min_rays` cameras are ghosts
/// (the phantom intersections of rays of different markers) and are rejected.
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
  /// Largest epipolar distance (pixels) of a blob pair, and largest reprojection error of a
  /// supporting blob.
  double max_epipolar_px = 2.0;
  double max_reprojection_px = 2.0;
  /// Fewest cameras a point must be seen by; points with fewer rays are rejected as ghosts.
  int min_rays = 3;
  /// Depth range in front of both cameras (metres) for a candidate pair.
  double min_depth_m = 0.05;
  double max_depth_m = 100.0;
  /// Options of the final triangulation of each point (its method, weights, covariance).
  TriangulationOptions triangulation{};

  /// Fails with kInvalidArgument, naming the field, when a pixel tolerance is not positive and
  /// finite, min_rays < 2, the depth range is not 0 ≤ min_depth_m < max_depth_m, or
  /// `triangulation` does not validate.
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
/// (KINEMA_ASSERT): every blob's camera index is in range. Deterministic: ties break by blob order.
[[nodiscard]] CorrespondenceResult match_unlabelled(std::span<const Camera> rig,
                                                    std::span<const Observation> blobs,
                                                    const CorrespondenceOptions& options = {});

}  // namespace kinema::mocap
