#pragma once
/// @file
/// The static background of a camera's view, for subtraction before marker detection (the lecture:
/// "if background static, it can be subtracted"): a per-pixel level and spread, learnt either as
/// the median of a set of frames or as running statistics updated frame by frame.

#include <cstdint>
#include <span>
#include <vector>

#include "kinema/core/image.hpp"
#include "kinema/core/result.hpp"

namespace kinema::mocap {

/// A learnt background: per pixel, the typical grey level and its spread (one standard deviation,
/// grey levels). Static reflections show up as bright background levels and so are not detected.
struct Background {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> level{};  ///< Row-major, width × height.
  std::vector<float> spread{};        ///< Row-major, width × height; ≥ 0.
};

/// The per-pixel median of `frames` and, as the spread, 1.4826 × the median absolute deviation
/// (the standard deviation for Gaussian noise, robust to markers passing through). Markers that
/// move do not survive a median over enough frames; one that stands still for more than half of
/// them becomes background. Fails with kInvalidArgument when `frames` is empty, a view is invalid
/// or the sizes differ. O(pixels × frames).
[[nodiscard]] core::Result<Background> median_background(std::span<const core::ImageView8> frames);

/// Running background statistics: an exponentially weighted mean and variance per pixel, for
/// long takes and slowly changing light. The first update sets the mean to the frame.
struct RunningBackground {
  int width = 0;
  int height = 0;
  std::vector<float> mean{};
  std::vector<float> variance{};
  int frames = 0;

  /// Blends `frame` in with weight `rate` (0 < rate ≤ 1; about 2 / (frames remembered)). Pixels
  /// brighter than mean + `exclude_sigmas` σ (a marker passing) update the variance only, so
  /// markers do not bleed into the background. Fails with kInvalidArgument for an invalid view, a
  /// size other than the first frame's, or a rate outside (0, 1].
  [[nodiscard]] core::Result<void> update(const core::ImageView8& frame, double rate = 0.05,
                                          double exclude_sigmas = 4.0);
  /// The current model as a Background (levels rounded to grey levels).
  [[nodiscard]] Background background() const;
};

}  // namespace kinema::mocap
