#pragma once
/// @file
/// Geometric Jacobians and the centre of mass.
///
/// The Jacobian J (6 × columns) of a point p fixed to joint j maps DOF velocities v (the layout of
/// Skeleton::dof_begin; the derivative along `integrate`) to the point's world linear velocity
/// (rows 0–2, metres per unit of the DOF) and the joint frame's world angular velocity (rows 3–5,
/// radians per unit): [ṗ; ω] = J v. A revolute DOF with world axis a through origin o contributes
/// [a × (p − o); a], a prismatic one [a; 0]. DOFs that do not move joint j give zero columns.
#include <span>

#include <Eigen/Core>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// A 6 × n Jacobian block.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// Full Jacobian (6 × dof_count()) of `point_in_joint` (joint frame) on joint `j`, for pose q whose
/// world transforms `world` come from forward_kinematics(q). `out` must be 6 × dof_count(); it is
/// overwritten. O(depth of j), no allocation.
void jacobian(const Skeleton& skeleton, std::span<const double> q,
              std::span<const math::RigidTransform> world, JointId j,
              const math::Vec3& point_in_joint, Eigen::Ref<Jacobian> out);

/// The columns for a subset of DOFs only: column k of `out` is DOF dofs[k] (indices into the DOF
/// layout, each in [0, dof_count())). `out` must be 6 × dofs.size().
void jacobian(const Skeleton& skeleton, std::span<const double> q,
              std::span<const math::RigidTransform> world, JointId j,
              const math::Vec3& point_in_joint, std::span<const int> dofs,
              Eigen::Ref<Jacobian> out);

/// Mass of one segment: `mass` kilograms at `center_in_joint` in joint `joint`'s frame.
struct SegmentMass {
  JointId joint{};
  double mass = 0.0;
  math::Vec3 center_in_joint = math::Vec3::Zero();
};

/// The whole-body centre of mass in the world frame. Fails with kInvalidArgument when a mass is
/// negative or not finite, a joint id is out of range, or the total mass is not positive.
[[nodiscard]] core::Result<math::Vec3> center_of_mass(const Skeleton& skeleton,
                                                      std::span<const math::RigidTransform> world,
                                                      std::span<const SegmentMass> segments);

}  // namespace kinema::skeleton
