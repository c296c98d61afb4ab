#pragma once
/// @file
/// What the capture pipeline reconstructs from, and what it is judged against: a take as a studio
/// records it (calibration takes and what the cameras sent) and, for a simulated take, its ground
/// truth. In memory: io/take.hpp reads and writes them as a take directory. World frame Z up,
/// metres, pixels as in mocap/camera/camera.hpp.
#include <memory>
#include <vector>

#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/pipeline/frame_source.hpp"

namespace kinema::mocap {

/// A recorded take: the calibration takes and the cameras' data.
struct CaptureTake {
  double frame_rate = 0.0;  ///< Frames per second of the take (> 0).
  /// The cameras: names, image sizes and nominal intrinsics (a lens data sheet); poses ignored.
  std::vector<Camera> nominal_rig{};
  Wand wand{};                             ///< The calibration wand's spacings.
  TakeObservations wand_observations{};    ///< The wand take: unlabelled blobs per frame.
  LFrame lframe{};                         ///< The L-frame's layout; empty: no world frame set.
  TakeObservations lframe_observations{};  ///< The L-frame standing still: unlabelled blobs.
  /// What on-camera centroiding sent: unlabelled blobs per frame (used when `images` is null).
  TakeObservations blobs{};
  /// The cameras' frames: detected instead of using `blobs` when set. Shared: sources are cheap
  /// handles on files or a renderer.
  std::shared_ptr<const FrameSource> images{};
  /// Frames of the empty volume (for the median background); optional.
  std::shared_ptr<const FrameSource> empty_volume{};
};

/// The truth of a simulated take (any part may be empty: what is missing is not compared).
struct GroundTruth {
  std::vector<Camera> rig{};         ///< The true cameras.
  MarkerTrajectories markers{};      ///< The true 3-D markers per frame.
  MarkerTrajectories joints{};       ///< The true joint centres per frame (a skeleton's).
  TakeObservations projections{};    ///< Labelled exact projections of the visible markers.
  double marker_diameter_m = 0.014;  ///< For the detection report's isolated-marker test.
};

}  // namespace kinema::mocap
