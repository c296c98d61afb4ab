#pragma once
/// @file
/// Marker detection over every frame of every camera of a frame source: a background learnt per
/// camera (the median of frames of the empty volume or of the take, or running statistics), then
/// mocap::detect_markers on each frame (frames in parallel), the detections as unlabelled
/// observations (weight = roundness: a merged blob scores low). Pixels as in
/// mocap/camera/camera.hpp.
#include <cstddef>
#include <string_view>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/detect/detect.hpp"
#include "kinema/mocap/pipeline/frame_source.hpp"

namespace kinema::mocap {

/// How each camera's background is learnt before subtraction.
enum class BackgroundMode {
  kMedian,   ///< Per-pixel median (mocap::median_background) of frames of the empty volume, or of
             ///< frames spread over the take.
  kRunning,  ///< Running statistics (mocap::RunningBackground), frame by frame (sequential).
  kNone,     ///< No background: DetectOptions::threshold is an absolute level.
};

/// "median", "running", "none".
[[nodiscard]] std::string_view to_string(BackgroundMode mode) noexcept;
/// The mode spelled `name`; kInvalidArgument naming the three otherwise.
[[nodiscard]] core::Result<BackgroundMode> parse_background_mode(std::string_view name);

struct FrameDetectionOptions {
  DetectOptions detect{};
  BackgroundMode background = BackgroundMode::kMedian;
  /// Frames a median background is taken over (evenly spread over the source).
  int median_frames = 25;
  /// The running background's blending rate, and the frames it learns before it is subtracted.
  double running_rate = 0.05;
  int running_warmup_frames = 8;  ///< At least one frame is always learnt first.
  int threads = 0;                ///< 0: the hardware's count.

  /// Fails with kInvalidArgument, naming the field, when the threshold is outside 1 … 254 (8-bit
  /// frames), `detect` does not validate, median_frames < 1, running_rate is outside (0, 1],
  /// running_warmup_frames < 0 or threads < 0.
  [[nodiscard]] core::Result<void> validate() const;
};

/// What detection found in a frame source.
struct FrameDetections {
  /// Unlabelled observations of the source's cameras (weight = roundness), camera by camera.
  TakeObservations observations{};
  std::size_t images = 0;
  std::size_t detections = 0;
  std::size_t merged = 0;       ///< Blobs of two touching markers (flagged, or split in two).
  double detect_seconds = 0.0;  ///< In detection proper (not reading frames), all threads summed.
};

/// Detects markers in every frame of `frames`. With kMedian, each camera's background comes from
/// `empty_volume`'s frames of the camera of the same name when given (frames of the empty capture
/// volume, as studios record before a take), else from the take itself. One progress line per
/// camera. Fails with the source's error (kIo, kParse), or kInvalidArgument for bad options, a
/// source without cameras or frames, an empty volume lacking a camera, or a frame whose size
/// differs from its camera's others.
[[nodiscard]] core::Result<FrameDetections> detect_frames(const FrameSource& frames,
                                                          const FrameSource* empty_volume,
                                                          const FrameDetectionOptions& options = {},
                                                          const Progress& progress = {});

}  // namespace kinema::mocap
