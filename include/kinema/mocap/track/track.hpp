#pragma once
/// @file
/// Tracking: identities across frames for unlabelled marker points. Each frame's valid entries of
/// the input are only a point cloud (as `mocap reconstruct` writes U1 … Un); the tracker links them
/// into trajectories T1 … Tk.
///
/// Per frame: every live trajectory is predicted by its own Kalman filter (constant velocity or
/// constant acceleration; the process noise is estimated from the trajectory's innovations,
/// covariance matching after Mehra 1970); each trajectory's gate is the innovation's spread plus a
/// share of its speed, never wider than `neighbour_fraction` (½) of the distance to the nearest
/// other trajectory (the rule QTM documents against identity swaps); points and trajectories are
/// assigned globally by minimum total cost (Kuhn–Munkres on each connected component of the
/// gated pairs). Unmatched points start trajectories; a trajectory unseen for more than `max_gap`
/// frames dies. After the frame loop the pieces of the trajectories (their runs without a break)
/// are re-identified by rigid-cluster geometry: markers on one segment keep their distances, so a
/// returning marker is resumed where its cluster's rigid motion puts it, and a piece whose
/// distances to its cluster jump (a swap, a captured ghost) is cut at the jump and the rest
/// rejoined where the cluster agrees (as label_markers does, label.hpp). Short-lived trajectories
/// (ghosts: fewer than `min_length` samples) are not reported, unless `min_trajectory` asks for
/// them (for a labeller to judge).
#include <cstddef>
#include <memory>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::mocap {

/// The motion model of the per-trajectory Kalman filter.
enum class MotionModel {
  kConstantVelocity,
  kConstantAcceleration,
};

/// Options of track_markers. Distances in metres, durations in frames.
struct TrackOptions {
  MotionModel model = MotionModel::kConstantVelocity;
  /// Occlusion timeout: a trajectory unseen for more than this many frames dies (its marker
  /// may still be re-identified by its cluster later). ≥ 1.
  std::size_t max_gap = 60;
  /// A trajectory of the frame loop with fewer samples is a ghost (a reflection, noise) and is
  /// dropped before re-identification. ≥ 1.
  std::size_t min_length = 4;
  /// A reported trajectory (after re-identification) with fewer samples is a ghost too (≥ 1).
  /// Below min_length, the frame loop's fragments of min_trajectory … min_length − 1 samples are
  /// reported as well, each as a trajectory of its own (re-identification never joins them). To
  /// label the result afterwards (label_markers), pass 1 here, so that the labeller sees every
  /// sample: it takes a short piece only where the marker's rigid partners put it.
  std::size_t min_trajectory = 12;
  double measurement_noise_m = 0.001;  ///< Standard deviation of a point's position (> 0).
  double gate_sigmas = 4.5;            ///< Gate = this many innovation deviations … (> 0)
  double speed_gate_fraction = 0.5;  ///< … plus this share of the per-frame displacement (≥ 0)
  double min_gate_m = 0.02;          ///< … at least this (> 0) …
  double max_gate_m = 0.04;          ///< … at most this (≥ min_gate_m) …
  /// … and never wider than this share of the distance to the nearest other trajectory
  /// (0 < fraction ≤ 0.5 keeps gates disjoint).
  double neighbour_fraction = 0.5;
  /// Re-identify pieces by rigid-cluster geometry and repair swaps after the frame loop (false:
  /// the frame loop's trajectories as they are, ghosts still left out).
  bool reidentify = true;

  /// kInvalidArgument naming the field when a value is out of its range.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The outcome of track_markers.
struct TrackResult {
  /// T1 … Tk (world frame, metres; NaN where a trajectory is not seen), the input's rate and
  /// times, ordered by first appearance. Every position is one of the input's points, unchanged.
  MarkerTrajectories trajectories{};
  std::size_t frames = 0;
  std::size_t points = 0;  ///< Valid input points.
  std::size_t births = 0;  ///< Trajectories the frame loop started.
  std::size_t deaths = 0;  ///< Trajectories ended by the occlusion timeout.
  std::size_t pieces = 0;  ///< Runs without a break the frame loop produced (ghosts excluded).
  std::size_t reidentified = 0;        ///< Pieces joined to an earlier trajectory after a gap.
  std::size_t swaps_repaired = 0;      ///< Pieces split where their cluster distances jumped.
  std::size_t ghost_trajectories = 0;  ///< Short-lived trajectories left out.
  std::size_t unlabelled_points = 0;   ///< Input points in no reported trajectory.
};

/// Memory of track_markers' frame loop, reused between calls (opaque; no allocation in the loop
/// once it has grown to a take's size).
class TrackScratch {
 public:
  TrackScratch();
  ~TrackScratch();
  TrackScratch(TrackScratch&&) noexcept;
  TrackScratch& operator=(TrackScratch&&) noexcept;
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// A scratch for takes of up to `points_per_frame` points per frame (it grows if needed).
[[nodiscard]] TrackScratch make_track_scratch(std::size_t points_per_frame);

/// Links the unlabelled points of `points` (each frame's finite entries, columns carry no
/// identity) into trajectories (see the file comment). Fails with kInvalidArgument when
/// `points` does not validate or `options` does not. Cost: O(frames · n²) for n points per frame
/// in the frame loop (≥ 20,000 frames/s for 55 points, docs/PERFORMANCE.md), plus the
/// re-identification over pieces.
[[nodiscard]] core::Result<TrackResult> track_markers(const MarkerTrajectories& points,
                                                      const TrackOptions& options,
                                                      TrackScratch& scratch);
/// As above with a scratch of its own.
[[nodiscard]] core::Result<TrackResult> track_markers(const MarkerTrajectories& points,
                                                      const TrackOptions& options = {});

}  // namespace kinema::mocap
