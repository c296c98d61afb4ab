#pragma once
/// @file
/// Rotation between two directions, and the swing–twist decomposition q = swing · twist about an
/// axis (twist: the rotation about the axis; swing: about an axis perpendicular to it).

#include "kinema/math/types.hpp"

namespace kinema::math {

/// The smallest rotation taking direction `from` to direction `to` (neither needs to be unit).
/// For opposite directions the axis is an arbitrary perpendicular of `from` (deterministic); for a
/// zero vector the identity is returned.
[[nodiscard]] Quat rotation_between(const Vec3& from, const Vec3& to) noexcept;

struct SwingTwist {
  Quat swing = Quat::Identity();  ///< Rotation about an axis perpendicular to `axis`.
  Quat twist = Quat::Identity();  ///< Rotation about `axis`.
};

/// Decomposes unit q as q = swing · twist, twist about the unit `axis` (in the frame q acts from,
/// i.e. the body axis). When q is a half-turn about a perpendicular axis the twist is undefined and
/// the identity is returned as twist.
[[nodiscard]] SwingTwist swing_twist(const Quat& q, const Vec3& axis) noexcept;

/// Signed twist angle in (−π, π] of unit q about the unit axis.
[[nodiscard]] double twist_angle(const Quat& q, const Vec3& axis) noexcept;

}  // namespace kinema::math
