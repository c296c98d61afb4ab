#pragma once
/// @file
/// Rigid transforms (rotation + translation), the type every later module uses for poses.
/// A transform named b_from_a maps coordinates in frame a to frame b:
///   p_in_b = b_from_a.apply(p_in_a) = R p_in_a + t,
/// and names cancel when composing: c_from_a = c_from_b * b_from_a.

#include <span>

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

/// The outcome of fit_rigid_transform.
struct RigidFit {
  /// The proper rigid motion minimising Σ ‖b_from_a.apply(p_in_a[i]) − p_in_b[i]‖².
  RigidTransform b_from_a{};
  /// RMS of the residuals ‖b_from_a.apply(p_in_a[i]) − p_in_b[i]‖ at the fit (metres, or the
  /// points' unit); 0 for no points.
  double rms_m = 0.0;
  /// Fewer than 3 points, or points (nearly) collinear or coincident: the rotation about their
  /// line is not determined. `b_from_a` is still a proper motion that fits them as well as any.
  bool degenerate = true;
};

/// The least-squares rigid motion taking points in frame a onto the same points in frame b
/// (point i of one span is point i of the other): the centroids matched, the rotation from the SVD
/// H = U Σ Vᵀ of the cross-covariance H = Σ (p_a − c_a)(p_b − c_b)ᵀ as R = V diag(1, 1, det(V Uᵀ))
/// Uᵀ — Kabsch 1976 ("A solution for the best rotation to relate two sets of vectors"), with the
/// sign correction of Umeyama 1991 so that a mirrored point set still gives a proper rotation
/// (det R = +1), never a reflection. Precondition (KINEMA_ASSERT): the spans have the same size.
/// Never fails: an empty input gives the identity, degenerate geometry sets `degenerate`.
/// Cost: O(n) plus one 3 × 3 SVD; no allocation.
[[nodiscard]] RigidFit fit_rigid_transform(std::span<const Vec3> points_in_a,
                                           std::span<const Vec3> points_in_b);

}  // namespace kinema::math
