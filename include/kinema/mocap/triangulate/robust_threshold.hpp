#pragma once
/// @file
/// The automatic reprojection threshold of triangulation: a robust upper bound of the residual
/// distribution, `factor` times its `quantile` (defaults: 4.18 × the first quartile), never below
/// a floor. For isotropic Gaussian pixel noise σ the errors follow a Rayleigh distribution whose
/// first quartile is σ √(−2 ln 0.75) = 0.7585 σ, so the bound is 3.17 σ and keeps 99.35 % of them
/// — what median + 3 scaled MADs gives — but it stands up to three quarters of outliers (a
/// quantile's breakdown point), where the median and the MAD give way at half and drift well
/// before: with one camera's calibration off and keypoints that often disagree, a quarter of a
/// take's observations may be all that agree. Users rarely know in advance how well their keypoints
/// agree or that a camera is off; this bound follows the data.
#include <span>

#include "kinema/core/result.hpp"

namespace kinema::mocap {

struct AutomaticThresholdOptions {
  /// Which quantile of the residuals measures the noise (in (0, 1)).
  double quantile = 0.25;
  /// The threshold is this multiple of the quantile (finite, > 0): 4.1818 = 3.1720 / 0.75853, the
  /// Rayleigh distribution's 99.35 % point over its first quartile.
  double factor = 4.1818;
  /// The threshold is never lower than this (pixels, finite, > 0): noise-free or sub-pixel data
  /// would otherwise drop observations that agree.
  double min_threshold_px = 1.0;
  /// Estimation passes (≥ 1): the first triangulates with min_threshold_px, each next one with
  /// the previous pass's estimate; they stop early when it moves by less than 1 %.
  int max_passes = 20;
  /// Points the estimation triangulates per pass (≥ 1): a take with more uses every n-th point.
  int max_sample_points = 20'000;

  /// kInvalidArgument naming the first field out of its range above.
  [[nodiscard]] core::Result<void> validate() const;
};

/// factor × the quantile of `residuals_px` (pixels; the lower of the two neighbours, index
/// ⌊quantile · (n − 1)⌋ of the sorted residuals; an infinite residual — a point behind the camera
/// — counts as large), at least min_threshold_px; infinite for no residuals (nothing to bound) or
/// an infinite quantile. O(n) (nth_element). Precondition (KINEMA_ASSERT): options.validate()
/// succeeds.
[[nodiscard]] double robust_threshold_px(std::span<const double> residuals_px,
                                         const AutomaticThresholdOptions& options = {});

/// The median of `values` (the mean of the two middle ones for an even count); 0 when empty. O(n).
[[nodiscard]] double median_of(std::span<const double> values);

}  // namespace kinema::mocap
