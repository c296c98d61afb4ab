#pragma once
/// @file
/// Rigid transforms (rotation + translation), the type every later module uses for poses.
/// A transform named b_from_a maps coordinates in frame a to frame b:
///   p_in_b = b_from_a.apply(p_in_a) = R p_in_a + t,
/// and names cancel when composing: c_from_a = c_from_b * b_from_a.

#include "kinema/math/types.hpp"

namespace kinema::math {

/// A proper rigid motion x ↦ R x + t, R stored as a unit quaternion, t in metres.
struct RigidTransform {
  Quat rotation = Quat::Identity();
  Vec3 translation = Vec3::Zero();

  [[nodiscard]] static RigidTransform identity() noexcept { return {}; }
  /// From a 4×4 homogeneous matrix (upper-left block re-orthonormalised).
  [[nodiscard]] static RigidTransform from_matrix(const Mat4& m) noexcept;
  /// From an Eigen isometry.
  [[nodiscard]] static RigidTransform from_isometry(const Eigen::Isometry3d& iso) noexcept;

  /// Homogeneous 4×4 matrix [R t; 0 1].
  [[nodiscard]] Mat4 matrix() const noexcept;
  [[nodiscard]] Eigen::Isometry3d isometry() const noexcept;

  /// R p + t: a point.
  [[nodiscard]] Vec3 apply(const Vec3& point) const noexcept;
  /// R v: a direction (no translation).
  [[nodiscard]] Vec3 apply_vector(const Vec3& vector) const noexcept;
  /// The inverse a_from_b of b_from_a: (Rᵀ, −Rᵀ t).
  [[nodiscard]] RigidTransform inverse() const noexcept;

  /// Composition: (this * other)(p) = this(other(p)).
  [[nodiscard]] RigidTransform operator*(const RigidTransform& other) const noexcept;
};

/// Interpolation of rotation by slerp and of translation linearly; t in [0, 1].
[[nodiscard]] RigidTransform interpolate(const RigidTransform& a, const RigidTransform& b,
                                         double t) noexcept;
/// Screw-linear interpolation (ScLERP; Kavan et al. 2008): constant-speed motion along the screw
/// taking a to b — the translation follows a helix, not a straight line.
[[nodiscard]] RigidTransform interpolate_screw(const RigidTransform& a, const RigidTransform& b,
                                               double t) noexcept;
/// Largest of the rotation angle (radians) and translation distance (metres) between a and b —
/// handy in tests.
[[nodiscard]] double rotation_distance(const RigidTransform& a, const RigidTransform& b) noexcept;
[[nodiscard]] double translation_distance(const RigidTransform& a,
                                          const RigidTransform& b) noexcept;

}  // namespace kinema::math
