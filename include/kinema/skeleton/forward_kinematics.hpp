#pragma once
/// @file
/// Forward kinematics: world_from_joint for every joint of a pose.
///
/// Two implementations that tests hold against each other:
/// - `forward_kinematics_stack`, the lecture's algorithm kept as the reference: a depth-first
///   traversal of the tree with an explicit stack of 4×4 matrices (push going down a bone, pop
///   coming back up), each joint's matrix built from axis–angle matrices.
/// - `local_to_world` / `forward_kinematics`, the production pass: one forward loop over the flat
///   array, world_from_joint = world_from_parent · parent_from_joint, quaternions, no allocation.
/// "World" is the frame the roots' offsets are expressed in.
#include <span>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// world_from_joint from the local transforms parent_from_joint (what sampling and blending
/// produce). Preconditions: both spans have joint_count() entries and do not overlap. O(n), no
/// allocation.
void local_to_world(const Skeleton& skeleton, std::span<const math::RigidTransform> local,
                    std::span<math::RigidTransform> world);

/// world_from_joint for pose q (local transforms computed on the fly). Preconditions: q has
/// position_count() entries, world joint_count(). No allocation.
void forward_kinematics(const Skeleton& skeleton, std::span<const double> q,
                        std::span<math::RigidTransform> world);

/// Recomputes world_from_joint for the subtree of `root` only (root included) from `local`,
/// reading the parent's entry of `world` as it is: after editing the local transforms of a
/// subtree this costs O(subtree size).
void update_subtree(const Skeleton& skeleton, JointId root,
                    std::span<const math::RigidTransform> local,
                    std::span<math::RigidTransform> world);

/// The reference: the lecture's matrix-stack traversal. Same preconditions as forward_kinematics.
/// Allocates its stack; meant for tests and teaching, not for hot loops.
void forward_kinematics_stack(const Skeleton& skeleton, std::span<const double> q,
                              std::span<math::Mat4> world);

}  // namespace kinema::skeleton
