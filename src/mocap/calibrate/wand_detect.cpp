// Step 1 of the wand calibration: the wand among each view's blobs.
#include <fmt/format.h>

#include <array>
#include <cmath>
#include <limits>

#include "wand_steps.hpp"

#include "kinema/core/assert.hpp"

namespace kinema::mocap {

using math::Vec2;

namespace {

// More blobs than this in one view is not a wand take (a flooded frame): nothing is searched.
constexpr std::size_t kMaxBlobs = 40;

}  // namespace

WandSighting find_wand(const Camera& camera, std::span<const Vec2> blobs, const Wand& wand,
                       const WandOptions& options) {
  WandSighting out;
  if (blobs.size() < 3 || blobs.size() > kMaxBlobs || !(wand.a > 0.0) || !(wand.b > 0.0))
    return out;
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  // Ideal (undistorted) pixels for the geometric tests; at most kMaxBlobs, so no allocation.
  std::array<Vec2, kMaxBlobs> ideal;
  const double f = std::sqrt(camera.intrinsics.fx * camera.intrinsics.fy);
  for (std::size_t i = 0; i < blobs.size(); ++i)
    ideal[i] = detail::normalised_or_nan(camera, blobs[i]) * f;
  const std::span<const Vec2> ideal_used(ideal.data(), blobs.size());
  const double expected = std::log(wand.a / wand.b);
  const double tolerance = std::log1p(options.ratio_tolerance);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < ideal_used.size(); ++i) {
    for (std::size_t k = i + 1; k < ideal_used.size(); ++k) {
      const Vec2 d = ideal[k] - ideal[i];
      const double length = d.norm();
      if (!(length > 1.0)) continue;
      const Vec2 u = d / length;
      for (std::size_t j = 0; j < ideal_used.size(); ++j) {
        if (j == i || j == k || !ideal[j].allFinite()) continue;
        const Vec2 r = ideal[j] - ideal[i];
        const double along = r.dot(u);
        const double off = std::abs(r.x() * u.y() - r.y() * u.x());
        if (along <= 0.0 || along >= length || off > options.collinearity_px) continue;
        const double ratio = std::log(along / (length - along));
        // i = A (ratio a/b) or i = C (ratio b/a).
        const double as_a = std::abs(ratio - expected);
        const double as_c = std::abs(ratio + expected);
        const double e = std::min(as_a, as_c);
        if (e > tolerance) continue;
        const double score = e + off / options.collinearity_px;
        if (score < best) {
          best = score;
          out.found = true;
          const std::size_t a = as_a <= as_c ? i : k;
          const std::size_t c = as_a <= as_c ? k : i;
          out.abc = {blobs[a], blobs[j], blobs[c]};
        }
      }
    }
  }
  return out;
}

namespace detail {

core::Result<WandSightings> find_wand_in_frames(std::span<const Camera> rig,
                                                std::span<const ObservationFrame> frames,
                                                const Wand& wand, const WandOptions& options) {
  const std::size_t n_cameras = rig.size();
  // 1. The wand in every view.
  std::vector<std::vector<WandSighting>> seen;
  std::vector<std::vector<Vec2>> pixels(n_cameras);
  for (const ObservationFrame& frame : frames) {
    for (auto& p : pixels) p.clear();
    for (const Observation& o : frame)
      pixels[static_cast<std::size_t>(o.camera)].push_back(o.pixel);
    std::vector<WandSighting> row(n_cameras);
    int count = 0;
    for (std::size_t c = 0; c < n_cameras; ++c) {
      row[c] = find_wand(rig[c], pixels[c], wand, options);
      count += row[c].found ? 1 : 0;
    }
    if (count >= options.min_cameras_per_frame) seen.push_back(std::move(row));
  }
  if (seen.size() < 10)
    return core::numerical_error(
        fmt::format("the wand was found in only {} frames (at least 10 needed)", seen.size()));

  return seen;
}

}  // namespace detail
}  // namespace kinema::mocap
