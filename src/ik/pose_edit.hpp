#pragma once
// Private helpers of the ik module: turning one joint of a pose in the world frame.
#include <span>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik::detail {

/// Turns joint j about its own origin by the world rotation `correction` (world_from_j ←
/// correction · world_from_j, descendants following) and rewrites j's values in q. `world` is the
/// forward kinematics of q (only j's parent and j are read). Exact for kAfterOffset joints that
/// can hold the rotation (ball, free, Euler-triple channels; a revolute joint keeps the twist
/// about its axis). Fails as joint_values_from_local_transform does.
[[nodiscard]] core::Result<void> rotate_joint_in_world(const skeleton::Skeleton& skeleton,
                                                       std::span<double> q,
                                                       std::span<const math::RigidTransform> world,
                                                       skeleton::JointId j,
                                                       const math::Quat& correction);

}  // namespace kinema::ik::detail
