#include "kinema/curve/bake.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace kinema::curve {
namespace {

// A track description of linear keys through `samples` (one row of `width` per time).
TrackDesc dense_track(const PropertySlot& slot, std::span<const double> times,
                      const std::vector<double>& samples, std::size_t stride,
                      const ColorOptions& color) {
  TrackDesc d;
  d.name = slot.target;
  d.type = slot.type;
  d.color = color;
  d.keys.resize(times.size());
  for (std::size_t i = 0; i < times.size(); ++i) {
    TrackKey& k = d.keys[i];
    k.time = times[i];
    k.interpolation = Interpolation::kLinear;
    const auto first = samples.begin() + static_cast<std::ptrdiff_t>(i * stride + slot.offset);
    k.value.assign(first, first + static_cast<std::ptrdiff_t>(slot.width));
  }
  return d;
}

template <class Sample>
core::Result<Clip> bake_layout(const PropertyLayout& layout, std::span<const double> times,
                               std::string name, double rate, double duration, Sample sample,
                               const std::vector<ColorOptions>& colors) {
  const std::size_t stride = layout.size();
  std::vector<double> samples(times.size() * stride);
  for (std::size_t i = 0; i < times.size(); ++i) {
    sample(times[i], std::span<double>(samples.data() + i * stride, stride));
  }
  ClipDesc out;
  out.name = std::move(name);
  out.frame_rate = rate;
  out.duration = std::max(duration, times.back());
  const auto slots = layout.slots();
  for (std::size_t s = 0; s < slots.size(); ++s) {
    out.tracks.push_back(dense_track(slots[s], times, samples, stride, colors[s]));
  }
  return Clip::build(std::move(out));
}

}  // namespace

core::Result<std::vector<double>> bake_times(const BakeOptions& options, double duration,
                                             double default_rate) {
  if (!(options.rate >= 0.0)) {
    return core::invalid_argument(
        fmt::format("bake rate {} Hz must be positive (or 0 for the clip's rate)", options.rate));
  }
  const double rate = options.rate > 0.0 ? options.rate : default_rate;
  const double to = std::isnan(options.to) ? duration : options.to;
  if (!std::isfinite(rate) || !(rate > 0.0)) {
    return core::invalid_argument(fmt::format("bake rate {} Hz must be positive", rate));
  }
  if (!std::isfinite(options.from) || !std::isfinite(to) || to < options.from) {
    return core::invalid_argument(
        fmt::format("bake range [{}, {}] s is empty or not finite", options.from, to));
  }
  const double frames = std::floor((to - options.from) * rate + 1e-9);
  if (frames > 1e8) {
    return core::invalid_argument(fmt::format(
        "baking {} s at {} Hz would make {} frames (limit 10^8)", to - options.from, rate, frames));
  }
  std::vector<double> times;
  const auto count = static_cast<std::size_t>(frames) + 1;
  times.reserve(count + 1);
  for (std::size_t k = 0; k < count; ++k)
    times.push_back(options.from + static_cast<double>(k) / rate);
  if (to - times.back() > 1e-9 / rate) times.push_back(to);
  return times;
}

core::Result<Clip> bake(const Clip& clip, const BakeOptions& options) {
  auto times = bake_times(options, clip.duration(), clip.frame_rate());
  if (!times) return times.error();
  ClipScratch scratch = make_clip_scratch(clip);
  std::vector<ColorOptions> colors;
  for (const Track& t : clip.tracks()) {
    ColorOptions c = t.desc().color;
    c.key_encoding = c.output_encoding;  // the samples are in the output encoding
    colors.push_back(c);
  }
  const double rate = options.rate > 0.0 ? options.rate : clip.frame_rate();
  return bake_layout(
      clip.layout(), *times, clip.name(), rate, clip.duration(),
      [&](double t, std::span<double> v) { clip.evaluate(t, v, scratch); }, colors);
}

core::Result<Clip> bake(const LayerStack& stack, const BakeOptions& options) {
  double duration = 0.0;
  for (const Layer& l : stack.layers()) duration = std::max(duration, l.clip->duration());
  auto times = bake_times(options, duration, 30.0);
  if (!times) return times.error();
  LayerScratch scratch = make_layer_scratch(stack);
  std::vector<ColorOptions> colors(stack.layout().slots().size());
  for (std::size_t s = 0; s < colors.size(); ++s) {
    const PropertySlot& slot = stack.layout().slots()[s];
    for (const Layer& l : stack.layers()) {
      if (const PropertySlot* own = l.clip->layout().find(slot.target); own != nullptr) {
        const std::size_t index = static_cast<std::size_t>(own - l.clip->layout().slots().data());
        colors[s] = l.clip->tracks()[index].desc().color;
        colors[s].key_encoding = colors[s].output_encoding;
        break;
      }
    }
  }
  const double rate = options.rate > 0.0 ? options.rate : 30.0;
  return bake_layout(
      stack.layout(), *times, "baked", rate, duration,
      [&](double t, std::span<double> v) { stack.evaluate(t, v, scratch); }, colors);
}

}  // namespace kinema::curve
