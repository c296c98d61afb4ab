#include "kinema/mocap/studio/render.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace kinema::mocap {
namespace {

// SplitMix64: a fast, well-mixed stream for per-pixel noise (std::normal_distribution per pixel
// would cost ~20 ns a pixel, a 1280×1024 frame 25 ms).
struct SplitMix {
  std::uint64_t state;
  std::uint64_t next() noexcept {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
};

// 4096 Gaussian samples (unit σ) drawn once from the seed; pixels pick from the table with
// independent 12-bit indices, so the noise is Gaussian in distribution and uncorrelated between
// neighbouring pixels.
std::array<float, 4096> noise_table(std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x6B696E656D61ull);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::array<float, 4096> table{};
  for (float& v : table) v = normal(rng);
  return table;
}

void add_disc(const MarkerSpot& spot, const RenderOptions& options, std::vector<float>& light,
              int width, int height) {
  const int samples = spot.blur_px.squaredNorm() > 0.0 ? std::max(1, options.blur_samples) : 1;
  const double reach = spot.radius_px + 0.5 * options.edge_px + 1.0;
  const math::Vec2 lo =
      spot.centre_px - 0.5 * spot.blur_px.cwiseAbs() - math::Vec2::Constant(reach);
  const math::Vec2 hi =
      spot.centre_px + 0.5 * spot.blur_px.cwiseAbs() + math::Vec2::Constant(reach);
  if (!(lo.allFinite() && hi.allFinite())) return;
  const int x0 = static_cast<int>(std::max(0.0, std::floor(lo.x())));
  const int y0 = static_cast<int>(std::max(0.0, std::floor(lo.y())));
  const int x1 = static_cast<int>(std::min<double>(width - 1, std::ceil(hi.x())));
  const int y1 = static_cast<int>(std::min<double>(height - 1, std::ceil(hi.y())));
  if (x0 > x1 || y0 > y1) return;
  const double scale =
      std::clamp(spot.brightness, 0.0, 1.0) * (options.peak - options.background_level) / samples;
  for (int s = 0; s < samples; ++s) {
    // Samples at the centres of equal sub-intervals of the exposure: symmetric about mid-exposure.
    const double t = samples == 1 ? 0.0 : (s + 0.5) / samples - 0.5;
    const math::Vec2 c = spot.centre_px + t * spot.blur_px;
    for (int y = y0; y <= y1; ++y) {
      const double dy = y - c.y();
      float* row = light.data() + static_cast<std::size_t>(y) * width;
      for (int x = x0; x <= x1; ++x) {
        const double dx = x - c.x();
        // A sensor pixel integrates the light over its area: 3 × 3 samples across the pixel.
        double coverage = 0.0;
        for (double sy : {-1.0 / 3.0, 0.0, 1.0 / 3.0})
          for (double sx : {-1.0 / 3.0, 0.0, 1.0 / 3.0}) {
            const double ex = dx + sx;
            const double ey = dy + sy;
            coverage +=
                disc_coverage(std::sqrt(ex * ex + ey * ey), spot.radius_px, options.edge_px);
          }
        if (coverage > 0.0) row[x] += static_cast<float>(scale * coverage / 9.0);
      }
    }
  }
}

}  // namespace

double disc_coverage(double d, double radius_px, double edge_px) noexcept {
  const double half = 0.5 * std::max(edge_px, 1e-9);
  const double t = std::clamp((radius_px + half - d) / (2.0 * half), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

void render_markers(std::span<const MarkerSpot> markers, const RenderOptions& options,
                    std::uint64_t seed, core::Image8& image) {
  const int width = image.width;
  const int height = image.height;
  std::vector<float> light(static_cast<std::size_t>(width) * height, 0.0f);
  for (const MarkerSpot& spot : options.reflections) add_disc(spot, options, light, width, height);
  for (const MarkerSpot& spot : markers) add_disc(spot, options, light, width, height);
  const std::array<float, 4096> table = noise_table(seed);
  SplitMix rng{seed};
  const auto sigma = static_cast<float>(std::max(0.0, options.noise_sigma));
  const auto base = static_cast<float>(options.background_level);
  std::size_t i = 0;
  for (std::size_t p = 0; p < light.size(); p += 5) {
    // One 64-bit draw gives five 12-bit indices.
    std::uint64_t bits = rng.next();
    const std::size_t end = std::min(light.size(), p + 5);
    for (i = p; i < end; ++i, bits >>= 12) {
      const float v = base + light[i] + sigma * table[bits & 4095u];
      image.pixels[i] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
}

}  // namespace kinema::mocap
