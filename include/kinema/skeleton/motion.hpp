#pragma once
/// @file
/// A sampled motion: a skeleton and one pose vector per frame at a fixed frame rate (what a BVH
/// file holds), and the edits a converter needs: unit scaling, up-axis conversion, resampling.
#include <cstddef>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// Frames of poses at a fixed rate. `positions` is frame-major: frame i is
/// positions[i·n, (i+1)·n) with n = skeleton.position_count().
struct Motion {
  Skeleton skeleton;
  double frame_time = 1.0 / 30.0;  ///< Seconds between frames (> 0).
  std::size_t frame_count = 0;
  std::vector<double> positions{};

  /// Pose of frame i. Precondition: i < frame_count.
  [[nodiscard]] std::span<const double> frame(std::size_t i) const;
  [[nodiscard]] std::span<double> frame(std::size_t i);
  /// (frame_count − 1) · frame_time, 0 for fewer than two frames.
  [[nodiscard]] double duration() const noexcept;
};

/// Multiplies every length (offsets, translation channels and prismatic values, free-joint
/// translations) by `factor`. Fails with kInvalidArgument when factor is not finite and positive.
[[nodiscard]] core::Result<Motion> scale_lengths(const Motion& motion, double factor);

/// Re-expresses the motion in a world turned by `new_from_old` (a rotation): every offset, axis and
/// ball/free rotation is conjugated, so every world joint position p becomes R p and every world
/// joint rotation R W Rᵀ. Channel axes stay coordinate axes up to sign for the 24 axis-aligned
/// rotations. Y-up → Z-up is a +90° turn about x (`y_up_to_z_up()`).
[[nodiscard]] Motion change_basis(const Motion& motion, const math::Quat& new_from_old);
/// +90° about x: (x, y, z) ↦ (x, −z, y), taking a Y-up figure to Z-up.
[[nodiscard]] math::Quat y_up_to_z_up() noexcept;

/// Resamples to `fps` frames per second over the same duration (frame 0 kept; the last frame at
/// or before the end) by interpolate_pose between neighbouring frames (slerp of rotations). Fails
/// with kInvalidArgument when fps is not finite and positive, or the motion has no frames.
[[nodiscard]] core::Result<Motion> resample(const Motion& motion, double fps);

}  // namespace kinema::skeleton
