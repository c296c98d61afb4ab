#pragma once
// Private helpers of the ik module: what kind a DOF is, and random poses for restarts and
// workspace sampling.
#include <span>

#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik::detail {

/// True when DOF `dof` turns (revolute, a rotation channel, a ball or free joint's rotation).
[[nodiscard]] bool is_rotational_dof(const skeleton::Skeleton& skeleton, int dof);

/// Draws the DOFs `dofs` of q afresh: a scalar DOF uniformly in [lower[dof], upper[dof]] when both
/// are finite, an unlimited rotational one uniformly within ±π of its value in q (then clamped
/// to its bounds), a ball joint (its first DOF listed) uniformly over the rotations; free joints
/// and unlimited translations keep their values. lower and upper have dof_count() entries. The
/// caller clamps to the limits afterwards (cones).
void randomise_dofs(const skeleton::Skeleton& skeleton, std::span<const int> dofs,
                    std::span<const double> lower, std::span<const double> upper,
                    math::SplitMix64& rng, std::span<double> q);

}  // namespace kinema::ik::detail
