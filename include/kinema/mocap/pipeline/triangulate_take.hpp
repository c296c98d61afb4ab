#pragma once
/// @file
/// Triangulation of a whole take of 2-D observations with a calibrated rig: labelled observations
/// marker by marker (mocap::triangulate), unlabelled blobs frame by frame by the correspondence
/// search (mocap::match_unlabelled, points written U1 … Un sorted by x — identities across frames
/// are the tracker's job). What `kinema mocap triangulate` runs. World frame of the rig, metres.
///
/// Robust by default: labelled observations are triangulated with an automatic reprojection
/// threshold estimated from the take's own residuals (mocap/triangulate/robust_threshold.hpp), so
/// that a camera whose calibration is off is left out of the points it would spoil, and named in
/// the result's warnings.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/triangulate/robust_threshold.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {

struct TakeTriangulationOptions {
  /// Method, fewest cameras, reprojection rejection (pixels; infinite: automatic or none, below),
  /// lowest confidence (min_weight: observations below it are ignored), RANSAC.
  TriangulationOptions triangulation{};
  /// With an infinite triangulation.max_reprojection_px: true estimates the threshold of labelled
  /// observations from the take (`automatic`; RANSAC's inlier threshold becomes it too), false
  /// keeps every observation. Unlabelled blobs keep the correspondence search's own tolerances.
  bool automatic_threshold = true;
  AutomaticThresholdOptions automatic{};
  /// Frames per second of the output; 0: the observations' own.
  double frame_rate = 0.0;

  /// Fails with kInvalidArgument when `triangulation` or `automatic` does not validate or
  /// frame_rate is negative or not finite.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Use of one camera over a take.
struct CameraUse {
  /// Labelled: the camera's observations of the points triangulation was tried on (those with at
  /// least min_cameras views above min_weight). Unlabelled: its blobs in matched points.
  std::size_t observations = 0;
  std::size_t observations_used = 0;
  double reprojection_sum_px = 0.0;  ///< Sum of the used observations' reprojection errors.
  /// Median reprojection error (pixels) of the camera's observations of reconstructed points, kept
  /// or dropped: how far the points land from what this camera saw (0 when none).
  double median_reprojection_px = 0.0;
  [[nodiscard]] double mean_reprojection_px() const noexcept {
    return observations_used == 0 ? 0.0
                                  : reprojection_sum_px / static_cast<double>(observations_used);
  }
  /// The share of `observations` not used (0 when there are none).
  [[nodiscard]] double dropped_fraction() const noexcept {
    return observations == 0
               ? 0.0
               : 1.0 - static_cast<double>(observations_used) / static_cast<double>(observations);
  }
};

struct TriangulatedTake {
  MarkerTrajectories markers{};  ///< The observations' markers, or U1 … Un for blobs; NaN: gaps.
  bool unlabelled = false;
  std::vector<double> reprojection_px{};  ///< Per reconstructed point: its mean error (pixels).
  std::size_t cameras_used = 0;           ///< Observations used, summed over the points.
  std::size_t gaps_too_few_cameras = 0;   ///< Labelled: fewer than min_cameras usable views.
  std::size_t gaps_degenerate = 0;        ///< Labelled: parallel rays or behind a camera.
  std::size_t ghosts_rejected = 0;        ///< Unlabelled: candidates with too few rays.
  std::size_t unmatched_blobs = 0;        ///< Unlabelled: blobs in no point.
  std::vector<CameraUse> cameras{};       ///< Per rig camera.
  std::vector<std::size_t> points_per_marker{};
  /// The reprojection threshold the points were triangulated with (pixels; infinite: none).
  double threshold_px = 0.0;
  bool threshold_automatic = false;  ///< threshold_px was estimated from the take.
  int threshold_passes = 0;          ///< Estimation passes (0 unless automatic).
  /// One sentence per camera whose residuals are systematically large: its median reprojection
  /// error exceeds the threshold (with no threshold, the automatic estimate from the final
  /// residuals): "camera side: median 88 px, 94 % of its observations dropped: check its
  /// calibration". Labelled observations only.
  std::vector<std::string> warnings{};

  [[nodiscard]] std::size_t points() const noexcept { return reprojection_px.size(); }
  /// Frames × markers − points.
  [[nodiscard]] std::size_t gaps() const noexcept;
  [[nodiscard]] double mean_reprojection_px() const noexcept;
  [[nodiscard]] double median_reprojection_px() const;
  [[nodiscard]] double mean_cameras_used() const noexcept;
};

/// Triangulates every frame of `observations` (their cameras matched to `rig`'s by name). Fails
/// with kInvalidArgument for bad options, a camera the rig lacks (find_camera's error), or no
/// frame rate (neither the options nor the observations give one). O(frames × markers ×
/// triangulation) labelled, plus up to automatic.max_passes passes over at most
/// automatic.max_sample_points points for the automatic threshold; the correspondence search's
/// cost per frame unlabelled.
[[nodiscard]] core::Result<TriangulatedTake> triangulate_take(
    std::span<const Camera> rig, const TakeObservations& observations,
    const TakeTriangulationOptions& options = {});

}  // namespace kinema::mocap
