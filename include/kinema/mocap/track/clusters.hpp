#pragma once
/// @file
/// Rigid clusters of marker trajectories: markers on one body segment keep their distances while
/// the segment moves, so the pairs whose distance spreads little over the frames they are seen
/// together are partners, and groups of mutual partners are the segments (a pelvis, a thigh, a
/// rigid body). Labelling uses them to judge a template's match (label.hpp); gap filling and
/// re-identification rely on the same structure.
#include <cstddef>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::mocap {

/// Options of rigid_clusters. Distances in metres, durations in frames.
struct RigidClusterOptions {
  /// A pair is rigid when the standard deviation of its distance is at most this (> 0).
  double max_spread_m = 0.01;
  /// … over at least this many frames where both are seen (≥ 2; a still moment makes any pair
  /// look rigid, so the longer the better).
  std::size_t min_common = 30;
  /// Markers with fewer valid samples are left out (ghost flicker; ≥ 1).
  std::size_t min_samples = 30;
  /// The statistics sample at most about this many frames of a long take, evenly (≥ 1).
  std::size_t max_frames = 1500;

  /// kInvalidArgument naming the field when a value is out of its range.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The distance statistics of two markers (column indices of the input, a < b) over the sampled
/// frames where both are seen.
struct RigidPair {
  std::size_t a = 0;
  std::size_t b = 0;
  double mean_m = 0.0;     ///< Mean distance (metres).
  double spread_m = 0.0;   ///< Standard deviation of the distance (metres).
  std::size_t common = 0;  ///< Sampled frames where both are seen.
};

/// Markers of which every two form a rigid pair (one segment).
struct RigidCluster {
  std::vector<std::size_t> markers{};  ///< Column indices of the input, ascending.
  std::vector<RigidPair> pairs{};      ///< Every pair of `markers`, by (a, b).
};

/// The outcome of rigid_clusters.
struct RigidClusters {
  /// Clusters of two or more markers, ordered by their first marker; a marker belongs to at
  /// most one. A marker with no rigid partner (a ghost, a marker on a joint) is in none.
  std::vector<RigidCluster> clusters{};
  /// Every rigid pair of the take (also those between clusters' members that complete linkage
  /// kept apart), by (a, b).
  std::vector<RigidPair> pairs{};
  std::size_t frames_sampled = 0;  ///< Frames the statistics used.
};

/// The rigid pairs and clusters of `trajectories` (world frame, metres; any column names).
/// Clusters are grown by complete linkage: the rigid pairs in order of increasing spread join two
/// clusters when every pair across them is rigid, so that a marker rigid with two segments in
/// turn (a joint marker) does not chain them. Cost O(frames_sampled · m² + m³) for m markers of
/// `min_samples` or more. Fails with kInvalidArgument when `trajectories` or `options` does not
/// validate.
[[nodiscard]] core::Result<RigidClusters> rigid_clusters(const MarkerTrajectories& trajectories,
                                                         const RigidClusterOptions& options = {});

}  // namespace kinema::mocap
