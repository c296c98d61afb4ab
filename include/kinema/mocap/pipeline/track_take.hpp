#pragma once
/// @file
/// The capture's second half on reconstructed points: identities across frames
/// (mocap::track_markers), names from the take's marker set without a template (the set's body
/// model fitted to the take's best frames: mocap::label_take, then mocap::label_markers carries
/// the names along the trajectories) and gap filling (mocap::fill_gaps). `mocap reconstruct` runs
/// it after the triangulation when the take names its marker set. World frame, metres.
#include <cstddef>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/track/fill.hpp"
#include "kinema/mocap/track/label.hpp"
#include "kinema/mocap/track/marker_set_labelling.hpp"
#include "kinema/mocap/track/track.hpp"

namespace kinema::mocap {

struct TrackTakeOptions {
  TrackOptions track{};
  TakeLabellingOptions labelling{};  ///< How the seed frame is found and labelled.
  LabelOptions label{};              ///< How its names are carried along the trajectories.
  bool fill = true;                  ///< Fill the interior gaps of the named markers.
  FillOptions fill_options{};

  /// Fails as the parts' validate() do, naming the part.
  [[nodiscard]] core::Result<void> validate() const;
};

/// A take tracked, labelled and filled.
struct TrackedTake {
  /// The marker set's names in the set's order, then T1… for trajectories it does not name; NaN
  /// where a marker was not reconstructed (before filling).
  MarkerTrajectories labelled{};
  /// `labelled` with the gaps of the named markers filled (equal to it when filling is off).
  MarkerTrajectories filled{};
  std::size_t seed_frame = 0;         ///< The frame whose fitted labels seeded the take.
  std::size_t seed_markers = 0;       ///< Markers of the set the seed frame's fit assigned.
  std::size_t trajectories = 0;       ///< Columns of `labelled`.
  std::size_t named = 0;              ///< Set names that received samples.
  std::size_t swaps_repaired = 0;     ///< Tracker and labeller cuts where rigid partners broke.
  std::size_t unlabelled_points = 0;  ///< Reconstructed points in no named column.
  FillReport fill{};                  ///< What filled each gap (empty when filling is off).
  double seconds = 0.0;               ///< Wall time of the whole step.
};

/// Tracks the unlabelled `points` (any column names, each frame's points in any order, NaN where
/// none: Reconstruction::markers), names them with `model`'s markers and fills the named markers'
/// interior gaps. Fails with kInvalidArgument for invalid options or trajectories, and when no
/// frame holds three points (label_take's error), each prefixed by the step that failed.
[[nodiscard]] core::Result<TrackedTake> track_take(const MarkerTrajectories& points,
                                                   const MarkerSetModel& model,
                                                   const TrackTakeOptions& options = {});

}  // namespace kinema::mocap
