#pragma once
/// @file
/// A whole capture session in the virtual studio: the take filmed (mocap/studio/simulate.hpp),
/// what the cameras send (blobs with static reflections), the calibration takes (the studio's
/// wand waved through the volume, the default L-frame on the floor), the nominal rig a
/// calibration starts from — as the CaptureTake the pipeline reconstructs and the GroundTruth it
/// is judged against —, and the cameras' frames rendered on request as frame sources.
/// Deterministic for a seed. World frame Z up, metres.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/pipeline/capture.hpp"
#include "kinema/mocap/pipeline/frame_source.hpp"
#include "kinema/mocap/studio/render.hpp"
#include "kinema/mocap/studio/rig_layout.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::mocap {

struct CaptureSimulationOptions {
  SimulateOptions film{};   ///< Centroid noise, skin jitter, seed (every random choice follows it).
  int reflections = 2;      ///< Static reflections per camera.
  int wand_frames = 600;    ///< Frames of the wand take.
  int lframe_frames = 200;  ///< Frames of the L-frame take.
  /// The lenses' data sheet: the nominal rig's intrinsics (at each camera's size) and the exposure
  /// of rendered frames.
  CameraSpec lens{};
  /// The nominal rig keeps the rig's own focal lengths (a rig file) instead of the data sheet's.
  bool nominal_focal_from_rig = false;

  /// Fails with kInvalidArgument, naming the field, when `film` or `lens` does not validate,
  /// reflections < 0, wand_frames < 50 or lframe_frames < 1.
  [[nodiscard]] core::Result<void> validate() const;
};

/// A simulated capture session.
struct SimulatedCapture {
  Take filmed{};  ///< Per frame, marker and camera: position, projection, visibility; joints.
  std::vector<std::vector<MarkerSpot>> reflections{};  ///< Per camera.
  /// What the studio's system recorded: nominal rig, wand (kWandA_m, kWandB_m) and L-frame
  /// (default_lframe) takes, blobs; no frame sources (see rendered_frames).
  CaptureTake capture{};
  GroundTruth truth{};      ///< The rig, the markers and their visible projections.
  double exposure_s = 0.0;  ///< Shutter time of rendered frames (the lens's).
  std::uint64_t seed = 1;   ///< Of the sensor noise of rendered frames.
};

/// Films `motion` (staged: metres, Z up — mocap::stage_motion) carrying `markers` with `rig`, and
/// records the calibration takes with the same cameras. Fails with kInvalidArgument for bad
/// options, an invalid camera or a motion without frames (simulate_take's refusals).
[[nodiscard]] core::Result<SimulatedCapture> simulate_capture(
    const skeleton::Motion& motion, const skeleton::PlacedMarkerSet& markers,
    std::span<const Camera> rig, const CaptureSimulationOptions& options = {});

/// The cameras' frames of the take, rendered on request (mocap::render_take_frame with each
/// camera's reflections, exposure and seed of `capture`): a frame source owning a copy of what it
/// needs. Reading is thread-safe and deterministic.
[[nodiscard]] std::shared_ptr<const FrameSource> rendered_frames(const SimulatedCapture& capture);

/// `frames` frames of the empty volume — sensor noise and the reflections, no markers — as a
/// studio records them before a take (for the median background).
[[nodiscard]] std::shared_ptr<const FrameSource> empty_volume_frames(
    const SimulatedCapture& capture, std::size_t frames = 10);

}  // namespace kinema::mocap
