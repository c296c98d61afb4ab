#pragma once
/// @file
/// Synthetic marker images: what a capture camera's sensor sees. Each retro-reflective marker is a
/// bright disc of its projected size with a soft edge, optionally smeared along its motion during
/// the exposure, on a dark noisy background with optional static bright spots (reflections).
/// Pixel coordinates follow docs/conventions.md (pixel centres at integers).

#include <cstdint>
#include <span>
#include <vector>

#include "kinema/core/image.hpp"
#include "kinema/math/types.hpp"

namespace kinema::mocap {

/// One disc to draw.
struct MarkerSpot {
  math::Vec2 centre_px = math::Vec2::Zero();  ///< Disc centre at mid-exposure (pixels).
  double radius_px = 3.0;                     ///< Projected marker radius (pixels).
  /// Image motion during the exposure (pixels): the centre sweeps from centre − blur/2 to
  /// centre + blur/2. Zero: a sharp disc.
  math::Vec2 blur_px = math::Vec2::Zero();
  double brightness = 1.0;  ///< Fraction of RenderOptions::peak, in [0, 1].
};

/// How the sensor image looks.
struct RenderOptions {
  int background_level = 16;  ///< Mean grey level of the empty image.
  double noise_sigma = 2.0;   ///< Gaussian sensor noise, grey levels (one standard deviation).
  int peak = 230;             ///< Grey level of a marker's centre at brightness 1.
  double edge_px = 1.2;       ///< Width of the soft edge (smoothstep from full to background).
  int blur_samples = 8;       ///< Sub-exposure samples for motion blur (≥ 1).
  /// Bright spots fixed in the image (reflections, lamps), drawn like markers.
  std::vector<MarkerSpot> reflections{};
};

/// Renders `markers` into `image` (which keeps its size; every pixel is overwritten). Overlapping
/// discs add their light and saturate at 255. Deterministic: the same seed gives the same noise.
/// Cost: one pass over the image for background and noise, plus each disc's bounding box.
void render_markers(std::span<const MarkerSpot> markers, const RenderOptions& options,
                    std::uint64_t seed, core::Image8& image);

/// The fraction of a disc's light a pixel centre at distance `d` from the disc centre receives:
/// 1 inside r − edge/2, 0 outside r + edge/2, smoothstep between. Radially symmetric, so the
/// light's centroid is the disc's centre.
[[nodiscard]] double disc_coverage(double d, double radius_px, double edge_px) noexcept;

}  // namespace kinema::mocap
