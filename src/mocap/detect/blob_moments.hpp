#pragma once
// A blob's intensity-weighted moments and their measurements, shared by the run-based detector
// (detect.cpp) and the flood-fill reference (detect_reference.cpp); internal to mocap/detect.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kinema/math/types.hpp"
#include "kinema/mocap/detect/detect.hpp"

namespace kinema::mocap::detail {

// Sums over a blob's pixels of w, w x, w y, w x², w y², w x y (w = pixel − level), its area,
// peak and bounding box.
struct Moments {
  std::int64_t weight = 0, wx = 0, wy = 0, wxx = 0, wyy = 0, wxy = 0;
  int area = 0, peak = 0, x_min = 0, x_max = 0, y_min = 0, y_max = 0;
};

// One pixel's share of a blob's moments and bounding box (weight w = pixel − level).
inline void add_pixel(Moments& m, int x, int y, std::int64_t w, int value) noexcept {
  m.weight += w;
  m.wx += w * x;
  m.wy += w * y;
  m.wxx += w * x * x;
  m.wyy += w * y * y;
  m.wxy += w * x * y;
  ++m.area;
  m.peak = std::max(m.peak, value);
  m.x_min = std::min(m.x_min, x);
  m.x_max = std::max(m.x_max, x);
  m.y_min = std::min(m.y_min, y);
  m.y_max = std::max(m.y_max, y);
}

// The detection of a blob's moments: centroid, roundness, radius, peak, merged and border flags.
inline Detection to_detection(const Moments& m, int width, int height,
                              const DetectOptions& options) {
  Detection d;
  const double w = static_cast<double>(m.weight);
  const double mx = static_cast<double>(m.wx) / w;
  const double my = static_cast<double>(m.wy) / w;
  d.centroid_px = math::Vec2(mx, my);
  const double cxx = static_cast<double>(m.wxx) / w - mx * mx;
  const double cyy = static_cast<double>(m.wyy) / w - my * my;
  const double cxy = static_cast<double>(m.wxy) / w - mx * my;
  const double mean = 0.5 * (cxx + cyy);
  const double half_gap = std::sqrt(std::max(0.0, 0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy));
  const double l_max = mean + half_gap;
  const double l_min = std::max(0.0, mean - half_gap);
  d.roundness = l_max > 0.0 ? std::sqrt(l_min / l_max) : 1.0;  // one pixel: a point, round
  d.area_px = m.area;
  d.radius_px = std::sqrt(static_cast<double>(m.area) / math::kPi);
  d.peak = m.peak;
  d.merged = d.roundness < options.merged_roundness;
  d.touches_border = m.x_min == 0 || m.y_min == 0 || m.x_max == width - 1 || m.y_max == height - 1;
  return d;
}

}  // namespace kinema::mocap::detail
