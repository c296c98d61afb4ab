#pragma once
/// @file
/// Key reduction: the fewest keys that stay within a tolerance of an animation's dense samples.
///
/// Vector-valued tracks (scalar, vectors, colours, points) get Bézier keys with aligned handles:
/// for a set of keys the tangents are fitted jointly by linear least squares to every sample
/// (one tangent per key, so the curve stays C¹), and keys are added greedily at the worst
/// sample of every segment that misses the tolerance until none does. Normal, quaternion and
/// transform tracks get keys with their smooth spherical interpolation (bezier: the C¹ rotation
/// spline and the spherical cubic), added the same greedy way, measured by angle. A track that
/// would not get fewer keys (e.g. a few easing keys, which Bézier keys only approximate) is kept
/// as it is.

#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/clip.hpp"

namespace kinema::curve {

struct ReduceOptions {
  /// Largest allowed distance between the reduced and the original value, in the track's units
  /// (Euclidean norm over the components; translation of transforms). Must be > 0.
  double tolerance = 1e-3;
  /// Largest allowed angle (radians) for normals and rotations; ≤ 0 uses `tolerance`.
  double angular_tolerance = 0.0;
  /// Dense sample rate (Hz) where the source has fewer keys than frames; 0 takes the clip's frame
  /// rate. Every original key time is sampled too.
  double sample_rate = 0.0;
};

/// What happened to one track.
struct TrackReduction {
  std::string target;
  std::size_t keys_before = 0;
  std::size_t keys_after = 0;
  std::size_t samples = 0;
  double max_error = 0.0;  ///< Worst error over the dense samples (units, or radians).
};

struct ReduceResult {
  Clip clip;
  std::vector<TrackReduction> tracks;
  /// keys before / keys after over all tracks.
  [[nodiscard]] double ratio() const noexcept;
};

/// Reduces every track of `clip`. Fails (kInvalidArgument) on a non-positive or non-finite
/// tolerance or sample rate. Cost: O(samples × keys kept) per track in the worst case.
[[nodiscard]] core::Result<ReduceResult> reduce_keys(const Clip& clip,
                                                     const ReduceOptions& options = {});

}  // namespace kinema::curve
