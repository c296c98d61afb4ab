#pragma once
/// @file
/// Labelling from a template: names for tracked trajectories from a labelled frame of the same
/// subject (mocap::LabelTemplate: a static trial, any labelled frame of a TRC or C3D file, or the
/// frame a marker set's body model produced).
///
/// The tracked trajectories are cut into pieces (their runs without a break). Seed: at every
/// `seed_stride`-th frame the template is aligned rigidly to the frame's points (iterative closest
/// points with a trimmed Kabsch fit, started from the previous frame's alignment or, when that
/// fails, from turns about the template's longest axis) and template markers and points are
/// matched by minimum total distance (Kuhn–Munkres); the frame with the most matches closer than
/// `seed_accept_m` labels the pieces seen there (a template marker unseen there starts where a
/// rigid fit of its nearest seen template neighbours puts it). Whole-body alignment is only right
/// where the pose resembles the template's, so the labels are then carried by the rigid structure
/// the data shows: labels whose distance spreads little over the frames labelled so far are
/// partners (one segment). Passes forward and backward in time from the seed keep a label on its
/// piece while it lasts and give a piece that appears (after an occlusion, a break) the free
/// label whose partners' rigid motion predicts it there, or whose partners' distances it keeps;
/// labelled samples that leave their partners' distances are cut away (swap repair), and pieces
/// still unlabelled take, by their distances over many frames and then by elimination, a label
/// free over all of them. Last, a label missing at a frame is predicted from its rigid partners
/// seen there (Kabsch from the nearest frame where it and they are seen) and takes an unlabelled
/// sample right there when both are each other's only near candidate. A template in another
/// pose (a static trial for a walk), which no frame matches as a whole, is seeded by the take's
/// rigid pairs instead (rigid_clusters, clusters.hpp): a match counts where the pairs keep the
/// template's distances. docs/mocap.md "Tracking and labelling" has the details and the
/// figures on real takes.
#include <cstddef>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/track/label_template.hpp"

namespace kinema::mocap {

/// Options of label_markers. Distances in metres.
struct LabelOptions {
  std::size_t seed_stride = 2;  ///< Every this-many-th frame votes (≥ 1).
  double seed_accept_m = 0.02;  ///< A template match closer than this is a vote (> 0).
  /// A piece is seeded when at least this share of its votes name one label (in (0.5, 1]).
  double seed_majority = 0.6;
  /// Pieces shorter than this are never labelled (ghost flicker; ≥ 1).
  std::size_t min_piece = 1;
  /// An input trajectory whose unlabelled samples are fewer than this in all gets no T column
  /// (its points count in unlabelled_points): with a tracker that reports every fragment
  /// (TrackOptions::min_trajectory = 1, so that the labeller sees them), the fragments no label
  /// takes are ghost flicker (≥ 1; 1 keeps every one).
  std::size_t min_unnamed = 1;

  /// kInvalidArgument naming the field when a value is out of its range.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The outcome of label_markers.
struct LabelResult {
  /// The template's names in its order, then T1 … for trajectories it does not name (pieces of
  /// one input trajectory that found no label stay together; see min_unnamed); NaN in gaps.
  /// Positions are the input's, unchanged.
  MarkerTrajectories trajectories{};
  std::size_t labelled = 0;           ///< Template labels that received samples.
  std::size_t unnamed = 0;            ///< T columns.
  std::size_t pieces = 0;             ///< Pieces the input was cut into.
  std::size_t swaps_repaired = 0;     ///< Pieces split where they left their cluster's prediction.
  std::size_t unlabelled_points = 0;  ///< Input points in no template-named column.
};

/// Names the trajectories of `tracked` (columns of any names, e.g. T1 … Tk from track_markers;
/// world frame, metres) from `label_template` (see the file comment). Fails with
/// kInvalidArgument when `tracked`, the template or `options` does not validate. Never invents a
/// position: every output sample is one of the input's.
[[nodiscard]] core::Result<LabelResult> label_markers(const MarkerTrajectories& tracked,
                                                      const LabelTemplate& label_template,
                                                      const LabelOptions& options = {});

}  // namespace kinema::mocap
