#pragma once
// Blender's continuous-acceleration auto-handle smoothing (internal to the curve module; see
// AutoSmoothing::kContinuousAcceleration in fcurve.hpp).

#include <span>
#include <vector>

#include "kinema/curve/fcurve.hpp"

namespace kinema::curve::detail {

/// The second pass of continuous-acceleration smoothing over keys whose handles the first pass
/// has computed (auto handles a third of their interval long in time). `held[i]` is true where
/// the first pass fixed key i's auto handles (flat at an auto-clamped extremum, or an eased end
/// key); `cyclic` is true when the curve repeats and both end keys are auto on both sides (the
/// first pass then took the end keys' neighbours through the cycle). Rewrites the heights of
/// auto and vector handles in place (and the aligned or mirrored partner of a rewritten handle);
/// a run whose system cannot be solved (a non-finite solution) keeps its first-pass handles.
/// Precondition: keys.size() == held.size() ≥ 2, times strictly increasing. O(keys) per solve;
/// the auto-clamped limits repeat the solve a few times at most.
void smooth_auto_handles(std::span<Key> keys, const std::vector<bool>& held, bool cyclic);

}  // namespace kinema::curve::detail
