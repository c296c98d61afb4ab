#pragma once
/// @file
/// Triangulation of a whole take of 2-D observations with a calibrated rig: labelled observations
/// marker by marker (mocap::triangulate), unlabelled blobs frame by frame by the correspondence
/// search (mocap::match_unlabelled, points written U1 … Un sorted by x — identities across frames
/// are the tracker's job). What `kinema mocap triangulate` runs. World frame of the rig, metres.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/triangulate/triangulate.hpp"

namespace kinema::mocap {

struct TakeTriangulationOptions {
  /// Method, fewest cameras, reprojection rejection (pixels; infinite: none), lowest confidence
  /// (min_weight: observations below it are ignored), RANSAC.
  TriangulationOptions triangulation{};
  /// Frames per second of the output; 0: the observations' own.
  double frame_rate = 0.0;

  /// Fails with kInvalidArgument when `triangulation` does not validate or frame_rate is negative
  /// or not finite.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Use of one camera over a take.
struct CameraUse {
  std::size_t observations_used = 0;
  double reprojection_sum_px = 0.0;  ///< Sum of the used observations' reprojection errors.
  [[nodiscard]] double mean_reprojection_px() const noexcept {
    return observations_used == 0 ? 0.0
                                  : reprojection_sum_px / static_cast<double>(observations_used);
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
/// triangulation) labelled; the correspondence search's cost per frame unlabelled.
[[nodiscard]] core::Result<TriangulatedTake> triangulate_take(
    std::span<const Camera> rig, const TakeObservations& observations,
    const TakeTriangulationOptions& options = {});

}  // namespace kinema::mocap
