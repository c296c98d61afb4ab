#include "kinema/mocap/triangulate/robust_threshold.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kinema/core/assert.hpp"

namespace kinema::mocap {

core::Result<void> AutomaticThresholdOptions::validate() const {
  const auto bad = [](const char* field, const std::string& what) {
    return core::invalid_argument(fmt::format("automatic threshold options: {} {}", field, what));
  };
  if (!(quantile > 0.0 && quantile < 1.0))
    return bad("quantile", fmt::format("{} must be in (0, 1)", quantile));
  if (!(factor > 0.0) || !std::isfinite(factor))
    return bad("factor", fmt::format("{} must be finite and > 0", factor));
  if (!(min_threshold_px > 0.0) || !std::isfinite(min_threshold_px))
    return bad("min_threshold_px",
               fmt::format("{} must be finite and > 0 pixels", min_threshold_px));
  if (max_passes < 1) return bad("max_passes", fmt::format("{} must be ≥ 1", max_passes));
  if (max_sample_points < 1)
    return bad("max_sample_points", fmt::format("{} must be ≥ 1", max_sample_points));
  return core::ok();
}

double median_of(std::span<const double> values) {
  if (values.empty()) return 0.0;
  std::vector<double> v(values.begin(), values.end());
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double robust_threshold_px(std::span<const double> residuals_px,
                           const AutomaticThresholdOptions& options) {
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  if (residuals_px.empty()) return std::numeric_limits<double>::infinity();
  std::vector<double> v(residuals_px.begin(), residuals_px.end());
  const auto at =
      v.begin() + static_cast<std::ptrdiff_t>(options.quantile * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), at, v.end());
  if (!std::isfinite(*at)) return std::numeric_limits<double>::infinity();
  return std::max(options.min_threshold_px, options.factor * *at);
}

}  // namespace kinema::mocap
