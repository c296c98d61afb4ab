#pragma once
/// @file
/// Analytic three-dimensional two-bone IK for limbs (shoulder–elbow–wrist, hip–knee–ankle), and the
/// aim (look-at) constraint. Both work on world positions and rotations and return world-frame
/// rotation corrections; the skeleton-level forms apply them to a pose vector.
///
/// Two-bone: the start joint at a, the mid joint at b, the end at c (world, metres), bone lengths
/// L1 = |b − a| and L2 = |c − b| kept. The end is placed on the line from a to the target at the
/// distance d clamped to [|L1 − L2|, L1 + L2] (optionally softened near full extension), and the
/// mid joint in the plane through that line and the pole vector: towards the pole (solution 0) or
/// away from it (solution 1), the two bend directions. The start correction turns the old chain
/// frame (bone 1, chain plane) onto the new one, the mid correction the second bone about the
/// plane's normal (exact for a hinge whose axis is that normal).
#include <array>
#include <span>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik {

/// Options of the two-bone solve.
struct TwoBoneOptions {
  /// Where the mid joint should point (world direction from the start joint; only its part
  /// perpendicular to the start–target line matters). When that part vanishes, the current bend
  /// plane is kept.
  math::Vec3 pole = math::Vec3::UnitY();
  /// Extra rotation of the bend plane about the start–target line, radians (the swivel angle).
  double twist = 0.0;
  /// Soft IK: in (0, 1]. Below full extension × soften the end follows the target exactly; beyond,
  /// the reach approaches full extension exponentially instead of snapping straight (1 = off).
  double soften = 1.0;
  /// Blend between the current pose (0) and the solution (1).
  double weight = 1.0;
};

/// One bend direction's answer, in the world frame.
struct TwoBoneSolution {
  math::Quat start_correction = math::Quat::Identity();  ///< Pre-multiplies world_from_start.
  math::Quat mid_correction = math::Quat::Identity();  ///< Pre-multiplies world_from_mid after it.
  math::Vec3 mid_position = math::Vec3::Zero();        ///< New mid joint (elbow) position.
  math::Vec3 end_position = math::Vec3::Zero();        ///< New end joint (wrist) position.
};

/// Both bend directions and whether the target is reached (within 1e-9 of L1 + L2 relative).
struct TwoBoneResult {
  std::array<TwoBoneSolution, 2> solutions{};  ///< [0] towards the pole, [1] away from it.
  bool reached = false;
  double distance = 0.0;  ///< |end − target| of the solutions (metres).
};

/// The two-bone solve on world positions. Degenerate input (zero bone lengths, target on the start
/// joint, non-finite values) returns identity corrections with reached = false; never NaN.
/// O(1), no allocation.
[[nodiscard]] TwoBoneResult solve_two_bone(const math::Vec3& start, const math::Vec3& mid,
                                           const math::Vec3& end, const math::Vec3& target,
                                           const TwoBoneOptions& options = {}) noexcept;

/// The two-bone solve on a pose: start, mid and end are joints of one chain (mid a descendant of
/// start, end of mid); the corrections are applied to start's and mid's rotations and q is
/// rewritten (ball joints and channel joints with an Euler triple exactly; a revolute mid joint
/// takes the correction's twist about its axis). `bend` picks the solution (0 towards the pole).
/// Fails with kInvalidArgument when the joints do not form such a chain, kUnsupported when a joint
/// cannot take a rotation (see pose_from_local_transforms). Precondition: q.size() ==
/// position_count().
[[nodiscard]] core::Result<TwoBoneResult> solve_two_bone(
    const skeleton::Skeleton& skeleton, std::span<double> q, skeleton::JointId start,
    skeleton::JointId mid, skeleton::JointId end, const math::Vec3& target,
    const TwoBoneOptions& options = {}, int bend = 0);

/// Options of the aim constraint.
struct AimOptions {
  math::Vec3 forward_in_joint = math::Vec3::UnitZ();  ///< The axis that should point at the target.
  math::Vec3 up_in_joint = math::Vec3::UnitY();  ///< The axis kept as close as possible to `up`.
  math::Vec3 up = math::Vec3::UnitY();           ///< World up.
  /// Where the aim starts, in the joint frame (e.g. the eyes, offset from the head joint).
  math::Vec3 offset_in_joint = math::Vec3::Zero();
  double weight = 1.0;  ///< Blend between the current (0) and the aimed rotation (1).
};

/// The world rotation correction that turns a joint (world_from_joint) so that forward_in_joint,
/// from the point offset_in_joint, points at `target` and up_in_joint lies in the plane of forward
/// and `up`. The rotation turns about the joint origin, so with an offset the aim line is solved
/// by a few fixed-point steps (exact for offset 0). Identity when the target sits on the aim
/// origin.
[[nodiscard]] math::Quat aim_correction(const math::RigidTransform& world_from_joint,
                                        const math::Vec3& target,
                                        const AimOptions& options = {}) noexcept;

/// The aim constraint on a pose: turns joint `j` (ball or Euler-triple channel joint) by
/// aim_correction and rewrites q. Fails with kUnsupported when the joint cannot take the rotation.
[[nodiscard]] core::Result<void> solve_aim(const skeleton::Skeleton& skeleton, std::span<double> q,
                                           skeleton::JointId j, const math::Vec3& target,
                                           const AimOptions& options = {});

}  // namespace kinema::ik
