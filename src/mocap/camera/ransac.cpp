#include "kinema/mocap/camera/ransac.hpp"

#include <fmt/format.h>

#include <cmath>

namespace kinema::mocap {

core::Result<void> RansacOptions::validate() const {
  if (trials < 1)
    return core::invalid_argument(fmt::format("RANSAC options: trials {} must be ≥ 1", trials));
  if (!(threshold_px > 0.0) || !std::isfinite(threshold_px))
    return core::invalid_argument(fmt::format(
        "RANSAC options: threshold_px {} must be a finite number of pixels > 0", threshold_px));
  return core::ok();
}

}  // namespace kinema::mocap
