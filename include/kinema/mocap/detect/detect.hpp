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

  /// Fails with kInvalidArgument, naming the field, when threshold is outside 1 … 65534,
  /// adaptive_sigmas is negative or not finite, the area range is not 1 ≤ min ≤ max, a roundness
  /// is outside [0, 1], min_peak is negative or max_detections < 1.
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
/// a pixel whose background is that bright never becomes foreground.
[[nodiscard]] Subtraction prepare_subtraction(const Background& background,
                                              const DetectOptions& options);

/// Caller-owned memory reused across frames (no allocation once warm).
struct DetectScratch {
  struct Run {
    int y = 0;
    int x0 = 0;
    int x1 = 0;  ///< Inclusive.
    int parent = 0;
    std::int64_t weight = 0, wx = 0, wxx = 0;
    int peak = 0;
  };
  struct Moments {
    std::int64_t weight = 0, wx = 0, wy = 0, wxx = 0, wyy = 0, wxy = 0;
    int area = 0, peak = 0, x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  };
  std::vector<Run> runs{};
  std::vector<int> component{};  ///< Per run: its component's index in `blobs`, or −1.
  std::vector<Moments> blobs{};
};

/// Detects markers in an 8-bit frame: foreground where pixel > threshold (absolute, or per pixel
/// from `subtraction` when given), 8-connected components, weights pixel − threshold level,
/// centroids, then the filters. `detections` is cleared and refilled in scan order of each blob's
/// first pixel. Preconditions (broken contract otherwise): `image.valid()`, and `subtraction`, when
/// given, has the image's size. O(pixels / 64 + marker pixels); no allocation once scratch is warm.
DetectionStats detect_markers(const core::ImageView8& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections,
                              const Subtraction* subtraction = nullptr);

/// The same for 16-bit frames, with an absolute threshold (no background subtraction).
DetectionStats detect_markers(const core::ImageView16& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections);

/// Detects markers in many frames on `threads` threads (0: the hardware's count), each with its
/// own scratch. `subtractions`, when not empty, gives each frame's background (entries may be
/// null). Results are in the order of `images`, identical to detecting one frame at a time.
[[nodiscard]] std::vector<std::vector<Detection>> detect_markers_batch(
    std::span<const core::ImageView8> images, const DetectOptions& options,
    std::span<const Subtraction* const> subtractions = {}, int threads = 0);

/// The straightforward reference detector (per-pixel flood fill), for tests: same results as
/// detect_markers up to the order of detections. Slow; allocates.
[[nodiscard]] std::vector<Detection> detect_markers_reference(
    const core::ImageView8& image, const DetectOptions& options,
    const Subtraction* subtraction = nullptr);

}  // namespace kinema::mocap
