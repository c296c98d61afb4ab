#pragma once
/// @file
/// Poses: the lecture's pose vector q and, equivalently, one local transform parent_from_joint per
/// joint; conversions both ways, limits, integration of velocities and pose interpolation.
/// No function here allocates; all spans are caller-owned and sized from the skeleton.
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// The rest pose: zeros, with identity quaternions for ball and free joints. position_count()
/// values.
[[nodiscard]] std::vector<double> rest_pose(const Skeleton& skeleton);

/// parent_from_joint of every joint for pose q. Quaternions in q need not be normalised (they are
/// normalised here; a zero quaternion reads as the identity).
/// Preconditions: q.size() == position_count(), local.size() == joint_count().
void local_transforms(const Skeleton& skeleton, std::span<const double> q,
                      std::span<math::RigidTransform> local);

/// The local transform of one joint for its own values `values` (position_count(j) entries).
[[nodiscard]] math::RigidTransform local_transform(const Skeleton& skeleton, JointId j,
                                                   std::span<const double> values);

/// The pose vector whose local transforms are closest to `local`: the inverse of local_transforms
/// wherever `local` is reachable. Per kind: revolute = twist angle about the axis, prismatic =
/// projection on the axis, ball/free = the rotation (and translation) itself; channel joints with
/// three rotation channels about coordinate axes (any sign, any valid Euler order) are exact
/// (Euler extraction; `previous`, when not empty, picks the angle triple nearest the previous
/// frame's so baked curves stay continuous), one rotation channel takes the twist angle, and other
/// combinations fail with kUnsupported naming the joint. Translation channels take the projection
/// of the translation on their axes (exact for orthonormal axes).
/// Preconditions: local.size() == joint_count(), q.size() == position_count(), previous empty or
/// position_count().
[[nodiscard]] core::Result<void> pose_from_local_transforms(
    const Skeleton& skeleton, std::span<const math::RigidTransform> local, std::span<double> q,
    std::span<const double> previous = {});

/// pose_from_local_transforms for one joint: its values (position_count(j) entries) for the local
/// transform parent_from_joint `local`; `previous`, when not empty, is the joint's previous values
/// (continuity of Euler triples). Same failures as pose_from_local_transforms, for this joint only.
[[nodiscard]] core::Result<void> joint_values_from_local_transform(
    const Skeleton& skeleton, JointId j, const math::RigidTransform& local,
    std::span<double> values, std::span<const double> previous = {});

/// True when every limited DOF of q is within its bounds (inclusive, plus `tolerance`) and every
/// ball joint inside its cone.
[[nodiscard]] bool within_limits(const Skeleton& skeleton, std::span<const double> q,
                                 double tolerance = 1e-12);
/// Clamps q in place: scalar DOFs to their bounds, ball joints to their cones (swing scaled back
/// onto the cone, twist clamped). Returns true when anything changed.
bool clamp_to_limits(const Skeleton& skeleton, std::span<double> q);

/// q ⊕ v·dt: scalar DOFs add, ball and free rotations compose q ← q · exp(ω dt) with ω in the joint
/// frame, free translations add in the articulation frame. v has dof_count() entries; out may
/// alias q. This is the step the Jacobian's columns are derivatives along.
void integrate(const Skeleton& skeleton, std::span<const double> q, std::span<const double> v,
               double dt, std::span<double> out);

/// Interpolates two poses at t ∈ [0, 1]: scalar values linearly, ball and free rotations by slerp,
/// and channel joints whose rotation channels form an Euler triple by slerp of their rotation
/// converted back to the angles nearest the linear blend (so no 2π jumps). out may alias a or b.
void interpolate_pose(const Skeleton& skeleton, std::span<const double> a,
                      std::span<const double> b, double t, std::span<double> out);

}  // namespace kinema::skeleton
