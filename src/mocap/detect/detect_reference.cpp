// The straightforward reference detector (per-pixel flood fill) the run-based one is tested
// against.
#include <utility>
#include <vector>

#include "blob_moments.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/mocap/detect/detect.hpp"

namespace kinema::mocap {

using detail::add_pixel;
using detail::Moments;
using detail::to_detection;

std::vector<Detection> detect_markers_reference(const core::ImageView8& image,
                                                const DetectOptions& options,
                                                const Subtraction* subtraction) {
  KINEMA_ASSERT(image.valid(), "detect_markers_reference: invalid image view");
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  const int width = image.width;
  const int height = image.height;
  const auto level = [&](int x, int y) {
    return subtraction != nullptr
               ? int{subtraction->threshold[static_cast<std::size_t>(y) * width + x]}
               : std::clamp(options.threshold, 0, 255);
  };
  std::vector<char> seen(static_cast<std::size_t>(width) * height, 0);
  std::vector<Detection> out;
  std::vector<std::pair<int, int>> stack;
  int components = 0;
  for (int y0 = 0; y0 < height; ++y0) {
    for (int x0 = 0; x0 < width; ++x0) {
      if (seen[static_cast<std::size_t>(y0) * width + x0] || image.at(x0, y0) <= level(x0, y0))
        continue;
      if (components++ >= options.max_detections) return out;
      Moments m{.x_min = x0, .x_max = x0, .y_min = y0, .y_max = y0};
      stack.assign(1, {x0, y0});
      seen[static_cast<std::size_t>(y0) * width + x0] = 1;
      while (!stack.empty()) {
        const auto [x, y] = stack.back();
        stack.pop_back();
        add_pixel(m, x, y, image.at(x, y) - level(x, y), image.at(x, y));
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int nx = x + dx;
            const int ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= width || ny >= height) continue;
            char& s = seen[static_cast<std::size_t>(ny) * width + nx];
            if (s || image.at(nx, ny) <= level(nx, ny)) continue;
            s = 1;
            stack.emplace_back(nx, ny);
          }
      }
      if (m.area < options.min_area_px || m.area > options.max_area_px ||
          m.peak <= options.min_peak)
        continue;
      Detection d = to_detection(m, width, height, options);
      if (d.roundness >= options.min_roundness) out.push_back(d);
    }
  }
  return out;
}

}  // namespace kinema::mocap
