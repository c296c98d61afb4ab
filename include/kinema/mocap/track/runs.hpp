#pragma once
/// @file
/// Runs and gaps of marker trajectories: where a marker is seen without a break, and where it is
/// not. Tracking, gap filling and filtering all work run by run (a Butterworth filter runs over
/// each contiguous run of a marker apart, a fill bridges one gap between two runs).
#include <cstddef>
#include <vector>

#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::mocap {

/// Consecutive frames [first, end) of a take.
struct FrameRange {
  std::size_t first = 0;
  std::size_t end = 0;  ///< One past the last frame.
  [[nodiscard]] std::size_t size() const noexcept { return end - first; }
  [[nodiscard]] bool empty() const noexcept { return end <= first; }
  friend bool operator==(const FrameRange&, const FrameRange&) = default;
};

/// A run of frames where a marker is missing (every coordinate not finite counts as missing).
struct Gap {
  FrameRange frames{};
  /// The gap touches the first frame of the take: no valid sample before it (filling it would
  /// be extrapolation).
  bool at_start = false;
  /// The gap touches the last frame: no valid sample after it.
  bool at_end = false;
  /// Valid on both sides: a gap that interpolation can bridge.
  [[nodiscard]] bool interior() const noexcept { return !at_start && !at_end; }
  friend bool operator==(const Gap&, const Gap&) = default;
};

/// True when every coordinate of `p` is finite (the marker is seen).
[[nodiscard]] bool is_valid_sample(const math::Vec3& p) noexcept;

/// The runs of frames where marker `marker` is seen, in frame order. A marker never seen has
/// none. Precondition: marker < trajectories.markers.size() and positions hold frames × markers.
[[nodiscard]] std::vector<FrameRange> valid_runs(const MarkerTrajectories& trajectories,
                                                 std::size_t marker);

/// The gaps of marker `marker`, in frame order (the complement of valid_runs). A marker never seen
/// has one gap over the whole take, at_start and at_end both true. Precondition as valid_runs.
[[nodiscard]] std::vector<Gap> gaps_of(const MarkerTrajectories& trajectories, std::size_t marker);

/// Number of valid samples of marker `marker`. Precondition as valid_runs.
[[nodiscard]] std::size_t valid_sample_count(const MarkerTrajectories& trajectories,
                                             std::size_t marker);

}  // namespace kinema::mocap
