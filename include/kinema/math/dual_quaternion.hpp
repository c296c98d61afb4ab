#pragma once
/// @file
/// Unit dual quaternions q̂ = r + ε d for rigid motions (Kavan, Collins, Žára & O'Sullivan 2008,
/// "Geometric skinning with approximate dual quaternion blending"): d = ½ t r for x ↦ R x + t.

#include <span>

#include "kinema/math/rigid_transform.hpp"

namespace kinema::math {

struct DualQuat {
  Quat real = Quat::Identity();
  Quat dual = Quat(0.0, 0.0, 0.0, 0.0);

  [[nodiscard]] static DualQuat from_transform(const RigidTransform& transform) noexcept;
  /// The rigid transform of a unit dual quaternion (normalised first).
  [[nodiscard]] RigidTransform to_transform() const noexcept;
  /// Product (this applied after other).
  [[nodiscard]] DualQuat operator*(const DualQuat& other) const noexcept;
  /// Quaternion conjugate of both parts (the inverse of a unit dual quaternion).
  [[nodiscard]] DualQuat conjugate() const noexcept;
  /// Divides both parts by ‖real‖ and removes the component of dual along real.
  [[nodiscard]] DualQuat normalized() const noexcept;
};

/// Dual quaternion linear blending (DLB) of weighted transforms, sign-aligned to the first.
/// Precondition: equal sizes, at least one non-zero weight.
[[nodiscard]] RigidTransform blend_dual_quaternions(std::span<const RigidTransform> transforms,
                                                    std::span<const double> weights);

}  // namespace kinema::math
