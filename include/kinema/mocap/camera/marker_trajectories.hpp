#pragma once
/// @file
/// Marker trajectories: named 3-D points over the frames of a take — markers reconstructed by
/// triangulation, true markers of a simulated take, or joint centres. World frame, metres,
/// seconds. TRC files hold them (io/trc.hpp); joints.json of a take directory too (io/take.hpp).
#include <cstddef>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::mocap {

/// Named points per frame; NaN where a point was not seen in a frame (a gap).
struct MarkerTrajectories {
  double frame_rate = 0.0;             ///< Frames per second (> 0).
  std::vector<std::string> markers{};  ///< Names, in column order.
  std::vector<double> times{};         ///< Per frame, seconds.
  /// Frame-major positions (metres): frame f, marker m at [f · markers.size() + m].
  std::vector<math::Vec3> positions{};

  [[nodiscard]] std::size_t frame_count() const noexcept { return times.size(); }
  /// Position of marker m at frame f (NaN in a gap). Precondition: in range.
  [[nodiscard]] const math::Vec3& at(std::size_t frame, std::size_t marker) const {
    return positions[frame * markers.size() + marker];
  }
  [[nodiscard]] math::Vec3& at(std::size_t frame, std::size_t marker) {
    return positions[frame * markers.size() + marker];
  }

  /// Fails with kInvalidArgument, saying which, when the frame rate is not positive and finite,
  /// a name is empty or repeated, a time is not finite, or `positions` does not hold
  /// frames × markers entries.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Trajectories of `markers` over `frame_count` frames at `frame_rate` (frame f at f / frame_rate
/// seconds), every position NaN (not seen yet). Precondition: frame_rate > 0.
[[nodiscard]] MarkerTrajectories make_trajectories(std::vector<std::string> markers,
                                                   std::size_t frame_count, double frame_rate);

}  // namespace kinema::mocap
