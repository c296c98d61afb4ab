#pragma once
/// @file
/// Marker detection in grey camera frames: threshold (fixed, or against a learnt background),
/// connected components of the bright pixels, intensity-weighted subpixel centroids, and filters on
/// area, roundness and brightness. Pixel coordinates follow docs/conventions.md: the centre of the
/// top-left pixel is (0, 0), u to the right, v down.
///
/// The inner loop tests 64 pixels at a time for any bright one (SSE2 where the target has it), so
/// the cost is close to one read of the image plus work proportional to the marker pixels.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "kinema/core/image.hpp"
#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/detect/background.hpp"

namespace kinema::mocap {

/// What a detector keeps and how it thresholds.
struct DetectOptions {
  /// Grey levels above the background a pixel must exceed to be a marker pixel. Without a
  /// background model this is an absolute level (pixels > threshold). 16-bit images: the same
  /// number in 16-bit units.
  int threshold = 40;
  /// Adaptive threshold (with a background model): a pixel must also exceed background +
  /// `adaptive_sigmas` × its spread, so noisy pixels need more. 0 turns it off.
  double adaptive_sigmas = 0.0;
  /// Components of fewer or more pixels are dropped.
  int min_area_px = 3;
  int max_area_px = 20000;
  /// Components less round than this (√(λ_min/λ_max) of the weighted second moments; a disc is 1,
  /// a line 0) are dropped as reflections off edges.
  double min_roundness = 0.3;
  /// Kept components less round than this are flagged `merged`: two markers touching in the image
  /// (two equal discs touching give 0.45, half overlapping 0.71).
  double merged_roundness = 0.8;
  /// Components whose brightest pixel is not above this (absolute grey) are dropped.
  int min_peak = 0;
  /// A frame with more components than this (a light left on, a threshold far too low) keeps only
  /// the first `max_detections` in scan order and sets DetectionStats::truncated.
  int max_detections = 4096;
  /// Split each merged blob into two detections by a two-centre fit (weighted k-means on its
  /// pixels, started along its major axis): two touching markers give two centroids.
  bool split_merged = false;

  /// kInvalidArgument naming the first field out of range: threshold outside [1, 65535] and
  /// min_peak outside [0, 65535] (16-bit grey; an 8-bit frame saturates at 255), adaptive_sigmas
  /// not finite and ≥ 0, min_area_px < 1 or max_area_px < min_area_px, a roundness outside
  /// [0, 1], max_detections < 1.
  [[nodiscard]] core::Result<void> validate() const;
};

/// One detected blob.
struct Detection {
  math::Vec2 centroid_px = math::Vec2::Zero();  ///< Intensity-weighted centroid (pixels).
  /// √(area / π): the radius of a disc of the thresholded area (a soft edge makes it larger than
  /// the marker's half-intensity radius, by about half the edge width at a low threshold).
  double radius_px = 0.0;
  int area_px = 0;              ///< Number of pixels above threshold.
  double roundness = 0.0;       ///< √(λ_min / λ_max) of the weighted second moments, in [0, 1].
  int peak = 0;                 ///< Brightest pixel (grey level of the input).
  bool merged = false;          ///< roundness < merged_roundness: probably two markers touching.
  bool touches_border = false;  ///< The blob reaches the image edge: its centroid is biased inward.
  bool split = false;           ///< One half of a merged blob (DetectOptions::split_merged).
  int component = -1;           ///< The connected component it came from (halves share one).
};

/// Appends one camera's detections to `frame` as unlabelled observations of camera `camera`: the
/// centroid is the pixel and the roundness the weight (a merged blob scores below
/// DetectOptions::merged_roundness). The one conversion from the detector's measurements to the
/// observations every later stage reads. O(detections).
void append_observations(std::span<const Detection> detections, int camera,
                         ObservationFrame& frame);

/// Counts of one frame's detection, for reports.
struct DetectionStats {
  int components = 0;  ///< Connected components found.
  int rejected_area = 0;
  int rejected_roundness = 0;
  int rejected_peak = 0;
  bool truncated = false;  ///< More than max_detections components.
};

/// A background prepared for detection: per-pixel threshold levels (background + threshold, or
/// the adaptive level) computed once and reused for every frame of a camera.
struct Subtraction {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> threshold{};  ///< A pixel is foreground when > its threshold.
  /// Per row, the lowest threshold of each whole 64-pixel chunk (width / 64 per row): lets the
  /// detector skip a chunk after reading only the image.
  std::vector<std::uint8_t> chunk_floor{};
};

/// Prepares `background` for `options` (threshold and adaptive_sigmas). Levels saturate at 255, so
/// a pixel whose background is that bright never becomes foreground. Precondition
/// (KINEMA_ASSERT): options.validate() succeeds.
[[nodiscard]] Subtraction prepare_subtraction(const Background& background,
                                              const DetectOptions& options);

class DetectScratch;
namespace detail {
struct DetectBuffers;  // src/mocap/detect/detect.cpp
[[nodiscard]] DetectBuffers& buffers_of(DetectScratch& scratch);
}  // namespace detail

/// The memory of detect_markers for one camera's frames (the scratch convention of
/// docs/architecture.md, "API shape": opaque, sized up front, made by make_detect_scratch): the
/// row runs, their components and the two-centre split's pixels. Reusing it frame after frame
/// makes detection allocation-free once it has seen a frame's worth of runs. Move-only; one per
/// thread.
class DetectScratch {
 public:
  DetectScratch(DetectScratch&&) noexcept;
  DetectScratch& operator=(DetectScratch&&) noexcept;
  DetectScratch(const DetectScratch&) = delete;
  DetectScratch& operator=(const DetectScratch&) = delete;
  ~DetectScratch();

 private:
  explicit DetectScratch(std::unique_ptr<detail::DetectBuffers> buffers) noexcept;
  friend DetectScratch make_detect_scratch(int width, int height, const DetectOptions& options);
  friend detail::DetectBuffers& detail::buffers_of(DetectScratch& scratch);
  std::unique_ptr<detail::DetectBuffers> buffers_;
};

/// A scratch for frames of width × height pixels detected with `options`: room for a few runs
/// per row and for up to options.max_detections components, reserved now. Any other frame size
/// works too (a larger or busier frame grows it once). Precondition (KINEMA_ASSERT): width and
/// height ≥ 0. Cost: O(height + max_detections) memory.
[[nodiscard]] DetectScratch make_detect_scratch(int width, int height,
                                                const DetectOptions& options = {});

/// Detects markers in an 8-bit frame: foreground where pixel > threshold (absolute, or per pixel
/// from `subtraction` when given), 8-connected components, weights pixel − threshold level,
/// centroids, then the filters. `detections` is cleared and refilled in scan order of each blob's
/// first pixel. Preconditions (KINEMA_ASSERT; broken contract otherwise): `image.valid()`,
/// options.validate() succeeds, `scratch` was made by make_detect_scratch (not moved from), and
/// `subtraction`, when given, has the image's size. O(pixels / 64 + marker pixels); no allocation
/// once the scratch is warm.
DetectionStats detect_markers(const core::ImageView8& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections,
                              const Subtraction* subtraction = nullptr);

/// The same for 16-bit frames, with an absolute threshold (no background subtraction).
DetectionStats detect_markers(const core::ImageView16& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections);

/// Detects markers in many frames on `threads` threads (0: the hardware's count;
/// core::parallel_for), each with its own scratch. `subtractions`, when not empty, gives each
/// frame's background (entries may be null). Results are in the order of `images`, identical to
/// detecting one frame at a time.
[[nodiscard]] std::vector<std::vector<Detection>> detect_markers_batch(
    std::span<const core::ImageView8> images, const DetectOptions& options,
    std::span<const Subtraction* const> subtractions = {}, int threads = 0);

/// The straightforward reference detector (per-pixel flood fill), for tests: same results as
/// detect_markers up to the order of detections. Slow; allocates.
[[nodiscard]] std::vector<Detection> detect_markers_reference(
    const core::ImageView8& image, const DetectOptions& options,
    const Subtraction* subtraction = nullptr);

}  // namespace kinema::mocap
