#pragma once
/// @file
/// The virtual capture studio: films a motion with a virtual rig. Per frame it gives the markers'
/// world positions (with soft-tissue jitter), their projections in every camera with visibility
/// (occluded by the body — limbs and trunk as capsules —, outside the image or behind the camera),
/// noisy 2-D centroids as a camera's on-board blob detection would report them, and on request
/// the grey images themselves (render.hpp). It also records the calibration takes: a wand waved
/// through the volume and an L-frame on the floor. Deterministic for a given seed.
///
/// World frame: Z up, metres, seconds (docs/conventions.md).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kinema/core/image.hpp"
#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/studio/render.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::mocap {

/// Why a marker is or is not seen by a camera in a frame.
enum class Visibility : std::uint8_t {
  kVisible,
  kOccluded,  ///< The ray to the camera passes through a body capsule.
  kOutside,   ///< Projects outside the image (its disc not wholly inside).
  kBehind,    ///< Behind the camera or closer than 10 cm.
};

/// How a motion file's units and axes become the studio's (metres, Z up, figure in the middle).
struct StageOptions {
  /// Metres per file unit; 0: guessed from the figure's standing height at its first frame
  /// (metres, centimetres, millimetres, inches, or the CMU database's 0.056444 m unit).
  double length_scale = 0.0;
  bool y_up = true;  ///< The file is Y-up (BVH): turned to Z-up.
  /// Move the figure so that the mean position of its body's root (the first joint that
  /// branches: the hips, not a ground root above them) over the take is above the origin.
  bool centre = true;

  /// Fails with kInvalidArgument when length_scale is negative or not finite.
  [[nodiscard]] core::Result<void> validate() const;
};

/// A motion ready for the studio, and what was done to it.
struct StagedMotion {
  skeleton::Motion motion;
  double length_scale = 1.0;              ///< Metres per file unit used.
  math::Vec3 shift = math::Vec3::Zero();  ///< Added to every world position (metres, Z up).
};

/// Frames [first, end) of `motion` — the part of a recording to film. Fails with kInvalidArgument
/// (quoting the motion's frame count) unless first < end ≤ frame_count.
[[nodiscard]] core::Result<skeleton::Motion> select_frames(const skeleton::Motion& motion,
                                                           std::size_t first, std::size_t end);

/// Scales, turns and centres a motion for filming. Fails with kInvalidArgument when the motion
/// has no frames, when the scale is not positive and finite, or when no unit makes the figure
/// 0.8–2.6 m tall (the scale must then be given).
[[nodiscard]] core::Result<StagedMotion> stage_motion(const skeleton::Motion& motion,
                                                      const StageOptions& options = {});

/// How the studio films.
struct SimulateOptions {
  double noise_px = 0.2;  ///< σ of the Gaussian noise on the 2-D centroids (pixels).
  double skin_jitter_m =
      0.002;  ///< RMS soft-tissue motion of each marker relative to its bone, per axis.
  std::uint64_t seed = 1;

  /// Fails with kInvalidArgument when noise_px is negative or not finite, or skin_jitter_m is
  /// outside [0, 0.1) metres.
  [[nodiscard]] core::Result<void> validate() const;
};

/// One marker seen (or not) by one camera in one frame.
struct MarkerView {
  math::Vec2 pixel = math::Vec2::Zero();  ///< Exact projection of the marker centre (pixels).
  math::Vec2 observed =
      math::Vec2::Zero();  ///< pixel + centroid noise (what blob detection reports).
  double radius_px = 0.0;  ///< Projected radius of the ball.
  Visibility visibility = Visibility::kBehind;
};

/// A filmed take with its ground truth.
struct Take {
  std::vector<Camera> cameras{};
  std::vector<std::string> marker_names{};
  std::vector<std::string> joint_names{};
  double frame_time = 1.0 / 120.0;
  std::size_t frame_count = 0;
  double marker_diameter_m = 0.014;
  std::vector<math::Vec3> markers_in_world{};  ///< [frame · markers + marker]
  std::vector<math::Vec3> joints_in_world{};   ///< [frame · joints + joint]
  std::vector<MarkerView> views{};  ///< [(frame · cameras + camera) · markers + marker]

  [[nodiscard]] const MarkerView& view(std::size_t frame, std::size_t camera,
                                       std::size_t marker) const {
    return views[(frame * cameras.size() + camera) * marker_names.size() + marker];
  }
  [[nodiscard]] const math::Vec3& marker(std::size_t frame, std::size_t m) const {
    return markers_in_world[frame * marker_names.size() + m];
  }
};

/// Films `motion` (metres, Z up) carrying `markers` with `cameras`. Fails with kInvalidArgument
/// when the motion has no frames, a camera is invalid (Camera::validate) or the options are
/// negative or not finite. Cost: O(frames × (joints + cameras × markers × capsules)).
[[nodiscard]] core::Result<Take> simulate_take(const skeleton::Motion& motion,
                                               const skeleton::PlacedMarkerSet& markers,
                                               std::span<const Camera> cameras,
                                               const SimulateOptions& options = {});

/// What one camera's sensor sees in frame `frame` of `take`: the visible markers as discs,
/// smeared by their image motion over `exposure_s` (from the neighbouring frames), on the
/// background of `render` (its reflections included). `image` is resized to the camera's size.
void render_take_frame(const Take& take, std::size_t frame, std::size_t camera, double exposure_s,
                       const RenderOptions& render, std::uint64_t seed, core::Image8& image);

/// What on-camera centroiding sends for a filmed take, and the static reflections in it.
struct OnCameraBlobs {
  /// Per camera, the bright spots fixed in its image (lamps, shiny fittings; 2–4 px): render them
  /// into the camera's images (RenderOptions::reflections) to film the same scene.
  std::vector<std::vector<MarkerSpot>> reflections{};
  /// Per frame and camera, unlabelled and shuffled: the visible markers' noisy centroids
  /// (MarkerView::observed) and the reflections with fresh centroid noise; the take's frame rate.
  TakeObservations blobs{};
};

/// The blobs of `take` with `reflections_per_camera` static reflections per camera, placed at
/// random 20 px or more inside each image, their centroid noise σ = `noise_px` (pixels).
/// Deterministic for `seed`. Precondition: reflections_per_camera ≥ 0.
[[nodiscard]] OnCameraBlobs on_camera_blobs(const Take& take, int reflections_per_camera,
                                            double noise_px, std::uint64_t seed);

/// The exact projections of the markers visible in each frame and camera: labelled observations
/// (their `marker` indexes the take's marker names), camera by camera, at the take's frame rate.
[[nodiscard]] TakeObservations visible_projections(const Take& take);

/// The studio's calibration wand: |AB| = 0.12 m, |BC| = 0.24 m (unequal, so that its ends are told
/// apart), waved through the box kWandCentre ± kWandHalfExtent (metres, Z up).
inline constexpr double kWandA_m = 0.12;
inline constexpr double kWandB_m = 0.24;
inline const math::Vec3 kWandCentre{0.0, 0.0, 1.0};
inline const math::Vec3 kWandHalfExtent{1.6, 1.6, 0.8};

/// A calibration wand's recording: per frame, each camera's blobs (pixels, shuffled, centroid
/// noise added) of the wand's three markers when the camera sees all three — unlabelled
/// observations of the cameras (frame rate 0: the caller knows it) —, and the truth.
struct WandTake {
  TakeObservations observations{};
  std::vector<std::array<math::Vec3, 3>> markers_in_world{};  ///< [frame] A, B, C
};

/// A wand with spacings a, b (metres) waved through the box centre ± half_extent in `frames`
/// frames along a smooth path (incommensurate sinusoids), turning as it goes. `seed` picks the
/// path and the noise.
[[nodiscard]] WandTake film_wand(std::span<const Camera> cameras, double a, double b,
                                 const math::Vec3& centre, const math::Vec3& half_extent,
                                 int frames, double noise_px, std::uint64_t seed);

/// Static markers (an L-frame on the floor) filmed for `frames` frames: per frame and camera, the
/// blobs of the markers in view (unlabelled observations, frame rate 0), with fresh centroid noise
/// each frame.
[[nodiscard]] TakeObservations film_static(std::span<const Camera> cameras,
                                           std::span<const math::Vec3> markers_in_world, int frames,
                                           double noise_px, std::uint64_t seed);

/// The default L-frame: four markers on the floor at (0, 0), (0.3, 0), (0.6, 0) and (0, 0.4)
/// metres, their centres at z = 0 (the world origin is the corner marker's centre).
[[nodiscard]] std::vector<math::Vec3> default_lframe();

}  // namespace kinema::mocap
