#pragma once
/// @file
/// Axis–angle and rotation vectors (the exponential map of SO(3)).
/// A rotation vector r = θ n has the unit axis n and the angle θ = ‖r‖ (radians, right-hand rule).

#include "kinema/math/types.hpp"

namespace kinema::math {

/// A rotation by `angle` radians about the unit vector `axis` (right-hand rule).
struct AxisAngle {
  Vec3 axis = Vec3::UnitX();
  double angle = 0.0;
};

/// Unit quaternion [cos θ/2, sin θ/2 n]. The axis is normalised; a zero axis gives the identity.
[[nodiscard]] Quat quat_from_axis_angle(const AxisAngle& axis_angle) noexcept;
/// Axis and angle of a non-zero quaternion, angle in [0, π] (the sign of q is irrelevant). For the
/// identity (angle 0) the axis is undefined and +x is returned. Accurate near 0 and near π.
[[nodiscard]] AxisAngle axis_angle_from_quat(const Quat& q);

/// exp map: unit quaternion of the rotation vector r. Accurate for ‖r‖ → 0 (series) and any ‖r‖.
[[nodiscard]] Quat quat_from_rotvec(const Vec3& rotvec) noexcept;
/// log map: rotation vector of a non-zero quaternion, ‖r‖ in [0, π]. Near π the axis is taken from
/// the larger of ±q so it stays accurate; exactly at π either direction is a valid answer.
[[nodiscard]] Vec3 rotvec_from_quat(const Quat& q);

/// Rotation matrix of a rotation vector (Rodrigues' formula, series near 0).
[[nodiscard]] Mat3 matrix_from_rotvec(const Vec3& rotvec) noexcept;
/// Skew-symmetric cross-product matrix [v]× with [v]× u = v × u.
[[nodiscard]] Mat3 skew(const Vec3& v) noexcept;

}  // namespace kinema::math
