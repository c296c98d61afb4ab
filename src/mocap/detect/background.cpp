#include "kinema/mocap/detect/background.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace kinema::mocap {

core::Result<Background> median_background(std::span<const core::ImageView8> frames) {
  if (frames.empty()) return core::invalid_argument("a median background needs at least one frame");
  const int width = frames[0].width;
  const int height = frames[0].height;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (!frames[f].valid())
      return core::invalid_argument(
          fmt::format("background frame {} is not a valid image view", f));
    if (frames[f].width != width || frames[f].height != height)
      return core::invalid_argument(fmt::format("background frame {} is {}×{}, the first is {}×{}",
                                                f, frames[f].width, frames[f].height, width,
                                                height));
  }
  Background bg;
  bg.width = width;
  bg.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  bg.level.resize(n);
  bg.spread.resize(n);
  // A 256-bin histogram per pixel would cost 256 steps a pixel; sorting the few frame values is
  // cheaper for the tens of frames a background is learnt from.
  std::vector<std::uint8_t> values(frames.size());
  std::vector<std::uint8_t> deviations(frames.size());
  const std::size_t mid = frames.size() / 2;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      for (std::size_t f = 0; f < frames.size(); ++f) values[f] = frames[f].row(y)[x];
      std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid),
                       values.end());
      const std::uint8_t median = values[mid];
      for (std::size_t f = 0; f < frames.size(); ++f)
        deviations[f] = static_cast<std::uint8_t>(std::abs(int{values[f]} - int{median}));
      std::nth_element(deviations.begin(), deviations.begin() + static_cast<std::ptrdiff_t>(mid),
                       deviations.end());
      const std::size_t i = static_cast<std::size_t>(y) * width + x;
      bg.level[i] = median;
      bg.spread[i] = 1.4826f * static_cast<float>(deviations[mid]);
    }
  }
  return bg;
}

core::Result<void> RunningBackground::update(const core::ImageView8& frame, double rate,
                                             double exclude_sigmas) {
  if (!frame.valid())
    return core::invalid_argument("the background frame is not a valid image view");
  if (!(rate > 0.0 && rate <= 1.0))
    return core::invalid_argument(fmt::format("a background rate of {} is outside (0, 1]", rate));
  if (frames > 0 && (frame.width != width || frame.height != height))
    return core::invalid_argument(fmt::format("a {}×{} frame cannot update a {}×{} background",
                                              frame.width, frame.height, width, height));
  if (frames == 0) {
    width = frame.width;
    height = frame.height;
    mean.resize(static_cast<std::size_t>(width) * height);
    variance.assign(mean.size(), 0.0f);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        mean[static_cast<std::size_t>(y) * width + x] = frame.row(y)[x];
    frames = 1;
    return core::ok();
  }
  const auto a = static_cast<float>(rate);
  const auto k2 = static_cast<float>(exclude_sigmas * exclude_sigmas);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = frame.row(y);
    float* m = mean.data() + static_cast<std::size_t>(y) * width;
    float* v = variance.data() + static_cast<std::size_t>(y) * width;
    for (int x = 0; x < width; ++x) {
      const float d = static_cast<float>(row[x]) - m[x];
      // A pixel far above its background is a marker going by: it must not brighten the mean.
      // The variance still learns, slowly, so a real change of light is accepted in the end.
      const float limit = k2 * std::max(v[x], 1.0f);
      const bool outlier = frames > 8 && d > 0.0f && d * d > limit;
      if (!outlier) m[x] += a * d;
      v[x] = (1.0f - a) * (v[x] + a * (outlier ? limit : d * d));
    }
  }
  ++frames;
  return core::ok();
}

Background RunningBackground::background() const {
  Background bg;
  bg.width = width;
  bg.height = height;
  bg.level.resize(mean.size());
  bg.spread.resize(mean.size());
  for (std::size_t i = 0; i < mean.size(); ++i) {
    bg.level[i] = static_cast<std::uint8_t>(std::clamp(std::lround(mean[i]), 0L, 255L));
    bg.spread[i] = std::sqrt(std::max(0.0f, variance[i]));
  }
  return bg;
}

}  // namespace kinema::mocap
