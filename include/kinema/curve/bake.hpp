#pragma once
/// @file
/// Baking: resampling a clip or a layer stack to a fixed frame rate, one linear key per frame
/// (slerp for normals and rotations), so that any animation becomes plain dense data.

#include <limits>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/curve/clip.hpp"

namespace kinema::curve {

/// What to bake.
struct BakeOptions {
  double rate = 0.0;  ///< Frames per second; 0 takes the clip's frame rate (stacks: 30).
  double from = 0.0;  ///< First frame time (seconds).
  /// Last time (seconds); NaN takes the clip's duration (stacks: the longest clip's duration).
  /// The last frame is the last grid time ≤ to, plus `to` itself when it falls between frames.
  double to = std::numeric_limits<double>::quiet_NaN();
};

/// The sample times of `options` for a source of `duration` seconds at `default_rate` fps.
/// Fails (kInvalidArgument) on a non-positive or non-finite rate, an empty or inverted range, or
/// more than 10⁸ samples.
[[nodiscard]] core::Result<std::vector<double>> bake_times(const BakeOptions& options,
                                                           double duration, double default_rate);

/// Resamples every track of `clip`. The result has the same targets, types and colour options,
/// constant extrapolation, the clip's name and the new rate. Fails as bake_times does.
[[nodiscard]] core::Result<Clip> bake(const Clip& clip, const BakeOptions& options = {});

/// Flattens a layer stack into one clip (every target of its layout, blended). Fails as
/// bake_times does.
[[nodiscard]] core::Result<Clip> bake(const LayerStack& stack, const BakeOptions& options = {});

}  // namespace kinema::curve
