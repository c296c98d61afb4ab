#pragma once
/// @file
/// The optical capture pipeline on a take, in memory: calibrate the rig from the wand take (and
/// the L-frame's world), detect the markers in the cameras' frames (or take the blobs the cameras
/// sent), match the unlabelled markers across cameras and triangulate them, frame by frame.
/// Later stages (track, fit) continue from its `Reconstruction`. World frame: the L-frame's (Z up,
/// metres), or the first camera's without one.
#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/pipeline/capture.hpp"
#include "kinema/mocap/pipeline/detect_frames.hpp"
#include "kinema/mocap/pipeline/track_take.hpp"
#include "kinema/skeleton/marker_set.hpp"

namespace kinema::mocap {

/// What becomes of a detected blob of two touching markers (roundness below
/// DetectOptions::merged_roundness): its centroid is neither marker's.
enum class MergedBlobs {
  kSplit,  ///< Split by a two-centre fit (DetectOptions::split_merged); halves still too elongated
           ///< are left out.
  kDrop,   ///< Left out of the matching.
};

/// "split", "drop".
[[nodiscard]] std::string_view to_string(MergedBlobs merged) noexcept;
/// The choice spelled `name`; kInvalidArgument naming both otherwise.
[[nodiscard]] core::Result<MergedBlobs> parse_merged_blobs(std::string_view name);

struct ReconstructOptions {
  /// Fewest cameras a marker needs; candidates seen by fewer are ghosts.
  int min_cameras = 2;
  /// Epipolar and reprojection tolerance of the correspondence search (pixels).
  double max_reprojection_px = 1.5;
  MergedBlobs merged = MergedBlobs::kSplit;
  /// Detection in the frames (threshold, background); `detect.split_merged` follows `merged`.
  FrameDetectionOptions detection{};
  WandOptions wand{};
  int threads = 0;  ///< Frames matched in parallel (and detected); 0: the hardware's count.
  /// The marker set the subject wears: when set, the reconstructed points are tracked, named with
  /// its markers (fitted on the generic humanoid: no template needed) and their gaps filled
  /// (track_take), into Reconstruction::tracked.
  std::optional<skeleton::MarkerSet> marker_set{};
  TrackTakeOptions tracking{};  ///< How, when marker_set is set.

  /// Fails with kInvalidArgument, naming the field, when min_cameras < 2, max_reprojection_px is
  /// not positive and finite, `detection` or (with a marker set) `tracking` does not validate, or
  /// threads < 0.
  [[nodiscard]] core::Result<void> validate() const;
};

/// A take reconstructed: the calibrated rig, the 2-D markers it used, and unlabelled 3-D markers.
struct Reconstruction {
  WandCalibration calibration{};  ///< calibration.cameras is the rig.
  double calibration_seconds = 0.0;
  /// The detections, when the take's frames were detected (else the take's blobs were used).
  std::optional<FrameDetections> detections{};
  /// Per frame, the reconstructed points in the world, sorted by x (no identities across frames:
  /// the tracker's job).
  std::vector<std::vector<math::Vec3>> points{};
  /// The points as trajectories U1 … Un (column k: the k-th point of a frame by x), NaN where a
  /// frame has fewer; the take's frame rate.
  MarkerTrajectories markers{};
  std::vector<int> ghosts_rejected{};  ///< Per frame: candidates with too few rays.
  double match_seconds = 0.0;          ///< Wall time of matching and triangulation.
  /// The points tracked, named with the marker set and filled (with
  /// ReconstructOptions::marker_set).
  std::optional<TrackedTake> tracked{};
  /// Why `tracked` is absent although a marker set was given (e.g. no frame with three points).
  std::string tracking_error{};

  /// The calibrated rig (world frame: the L-frame's, or the first camera's).
  [[nodiscard]] const std::vector<Camera>& rig() const noexcept { return calibration.cameras; }
  /// Frames reconstructed.
  [[nodiscard]] std::size_t frame_count() const noexcept { return points.size(); }
  /// Points over all frames.
  [[nodiscard]] std::size_t point_count() const noexcept;
};

/// Reconstructs `take`: calibrate_wand on its wand and L-frame takes (nominal rig as the start),
/// then detect_frames on `take.images` when set (against `take.empty_volume`) or the blobs, then
/// match_unlabelled per frame (min_rays = min_cameras, both tolerances max_reprojection_px). Blobs
/// whose weight (roundness) is below DetectOptions::merged_roundness are left out when detected.
/// With a marker set, then track_take on the points (the set on skeleton::generic_humanoid; a
/// failure there leaves `tracked` empty and says why in `tracking_error`, it does not fail the
/// reconstruction). Progress: one line per step. Fails with kInvalidArgument for bad options or a
/// take whose observations name cameras the rig lacks or has no frame rate, with the calibration's
/// error (prefixed "calibration: "), or with the frame source's. Cost: the calibration's (seconds),
/// then ~5 ms per frame of 8 cameras and 40 markers.
[[nodiscard]] core::Result<Reconstruction> reconstruct(const CaptureTake& take,
                                                       const ReconstructOptions& options = {},
                                                       const Progress& progress = {});

}  // namespace kinema::mocap
