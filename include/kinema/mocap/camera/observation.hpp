#pragma once
/// @file
/// 2-D observations: what the cameras of a capture saw. One type for every stage — the detector's
/// centroids, the studio's simulated blobs, a labelled keypoint, the input of triangulation and
/// correspondence, the wand's blobs — and the containers of a take: one frame's observations of
/// every camera, and a take's frames with its camera names, optional marker labels and frame rate
/// (read and written by io/observations.hpp).
///
/// Pixels as in mocap/camera/camera.hpp (the origin at the centre of the top-left pixel, u right,
/// v down). A camera is an index into a list of cameras — the rig's, or a TakeObservations' own
/// `cameras`; `find_camera` is the one name → index lookup.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/camera.hpp"

namespace kinema::mocap {

/// Marker label of an observation that has none (a blob).
inline constexpr int kUnlabelled = -1;

/// One 2-D observation of a point: which camera saw it, where (pixels), with what confidence
/// weight (OpenPose likelihood, blob roundness; it weights triangulation's least squares), and,
/// when labelled, which marker it is.
struct Observation {
  int camera = 0;                         ///< Index of the camera (rig or take order).
  math::Vec2 pixel = math::Vec2::Zero();  ///< Pixels.
  double weight = 1.0;                    ///< Confidence, ≥ 0.
  int marker = kUnlabelled;               ///< Index of the marker label, or kUnlabelled.

  [[nodiscard]] bool labelled() const noexcept { return marker != kUnlabelled; }
};

/// What every camera saw in one frame, in one list. Readers and the studio give it camera by
/// camera (in camera order) and, within a camera, in the source's order; algorithms take it as a
/// span (triangulation and correspondence: spans of one point's or one frame's observations).
using ObservationFrame = std::vector<Observation>;

/// The 2-D observations of a take: frames of observations whose `camera` indexes `cameras` and,
/// when labelled, whose `marker` indexes `markers`.
struct TakeObservations {
  double frame_rate = 0.0;             ///< Frames per second; 0 when the source does not say.
  std::vector<std::string> cameras{};  ///< Camera names (matched to a rig's by name).
  std::vector<std::string> markers{};  ///< Marker labels; empty: unlabelled blobs.
  std::vector<ObservationFrame> frames{};

  /// True when the observations carry marker labels.
  [[nodiscard]] bool labelled() const noexcept { return !markers.empty(); }
  [[nodiscard]] std::size_t frame_count() const noexcept { return frames.size(); }

  /// Fails with kInvalidArgument, saying which (frame, camera), when a camera or marker name is
  /// empty or repeated, the frame rate is negative or not finite, an observation's camera is out
  /// of range, its marker is out of range (labelled) or not kUnlabelled (unlabelled), its pixel is
  /// not finite, its weight negative or not finite, or a labelled frame holds one marker twice in
  /// one camera.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The index of the camera named `name` in `rig`. Fails with kInvalidArgument ("camera 'x' is
/// not in the rig (a, b, …)") located at `where` (the file the name came from, say) otherwise.
/// O(cameras).
[[nodiscard]] core::Result<int> find_camera(std::span<const Camera> rig, std::string_view name,
                                            const core::SourceLocation& where = {});

/// `observations` with their cameras put in `rig` order: `cameras` becomes the rig's names (all of
/// them, seen or not), every observation's camera index the rig's, and each frame is ordered camera
/// by camera (stably). Fails like find_camera, at `where`, for a camera the rig lacks.
[[nodiscard]] core::Result<TakeObservations> to_rig_order(const TakeObservations& observations,
                                                          std::span<const Camera> rig,
                                                          const core::SourceLocation& where = {});

/// The pixels camera `camera` saw in `frame`, in the frame's order (a wand finder's input).
[[nodiscard]] std::vector<math::Vec2> camera_pixels(std::span<const Observation> frame, int camera);

}  // namespace kinema::mocap
