#pragma once
/// @file
/// Quaternion algebra as the lecture defines it, on Eigen::Quaterniond (Hamilton convention).
///
/// A quaternion q = [s, v] has scalar part s = w and vector part v = (x, y, z). The product is
///   [s1, v1][s2, v2] = [s1 s2 − v1·v2,  s1 v2 + s2 v1 + v1 × v2]
/// (the same as Eigen's `operator*`). A unit quaternion q rotates a vector v (as the pure
/// quaternion [0, v]) by v' = q v q⁻¹. Chaining: Rot_q(Rot_p(v)) = Rot_{q p}(v) — the rotation
/// applied first stands on the *right*, exactly like matrices acting on column vectors.
///
/// Functions here accept any quaternion unless they say "unit"; those that divide by the norm
/// require a non-zero quaternion (a broken contract trips KINEMA_ASSERT).

#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

/// q + p, component-wise (Eigen has no quaternion addition).
[[nodiscard]] inline Quat add(const Quat& q, const Quat& p) noexcept {
  return Quat(q.coeffs() + p.coeffs());
}
/// q − p, component-wise.
[[nodiscard]] inline Quat subtract(const Quat& q, const Quat& p) noexcept {
  return Quat(q.coeffs() - p.coeffs());
}
/// s q, component-wise scaling by a real number.
[[nodiscard]] inline Quat scale(const Quat& q, double s) noexcept { return Quat(q.coeffs() * s); }
/// Four-dimensional dot product w1 w2 + v1·v2. For unit q, p: cos of half the angle between them.
[[nodiscard]] inline double dot(const Quat& q, const Quat& p) noexcept {
  return q.coeffs().dot(p.coeffs());
}
/// The Hamilton product q p = [s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2]. Evaluated by Eigen's
/// vectorised product; tests/math/quaternion_test.cpp checks it against the formula written out.
[[nodiscard]] inline Quat multiply(const Quat& q, const Quat& p) noexcept { return q * p; }
/// Conjugate q̄ = [s, −v].
[[nodiscard]] inline Quat conjugate(const Quat& q) noexcept { return q.conjugate(); }
/// Squared norm s² + v·v.
[[nodiscard]] inline double squared_norm(const Quat& q) noexcept {
  return q.coeffs().squaredNorm();
}
/// Norm ‖q‖ = sqrt(s² + v·v), without overflow or underflow for extreme components.
[[nodiscard]] inline double norm(const Quat& q) noexcept {
  const double n2 = squared_norm(q);
  if (n2 > 1e-290 && n2 < 1e290) [[likely]]
    return std::sqrt(n2);
  return q.coeffs().stableNorm();
}
/// Inverse of any non-zero quaternion: q⁻¹ = q̄ / ‖q‖². Precondition: q ≠ 0.
[[nodiscard]] Quat inverse(const Quat& q);
/// q / ‖q‖. Precondition: q ≠ 0 (KINEMA_DEBUG_ASSERT; hot path).
[[nodiscard]] inline Quat normalized(const Quat& q) {
  const double n = norm(q);
  KINEMA_DEBUG_ASSERT(n > 0.0, "normalising the zero quaternion");
  return scale(q, 1.0 / n);
}
/// True when | ‖q‖ − 1 | ≤ tolerance.
[[nodiscard]] inline bool is_unit(const Quat& q, double tolerance = 1e-9) noexcept {
  return std::abs(norm(q) - 1.0) <= tolerance;
}
/// The pure quaternion [0, v] that stands for a point or vector.
[[nodiscard]] inline Quat pure(const Vec3& v) noexcept { return {0.0, v.x(), v.y(), v.z()}; }
/// Rotation of v by any non-zero q: the vector part of q [0, v] q⁻¹. ‖result‖ = ‖v‖.
/// Precondition: q ≠ 0.
[[nodiscard]] Vec3 rotate(const Quat& q, const Vec3& v);
/// Rotation of v by a unit quaternion (fast path: v + w c + u × c with c = 2 u × v).
/// No check that q is unit.
[[nodiscard]] inline Vec3 rotate_unit(const Quat& q, const Vec3& v) noexcept {
  const Vec3 u = q.vec();
  const Vec3 c = 2.0 * u.cross(v);
  return v + q.w() * c + u.cross(c);
}
/// Quaternion exponential e^q = e^s [cos‖v‖, sin‖v‖ v/‖v‖]. For a pure q = [0, θ/2 n] this is the
/// unit quaternion of a rotation by θ about n. Accurate for ‖v‖ → 0 (series for sin x / x).
[[nodiscard]] Quat exp(const Quat& q) noexcept;
/// Principal logarithm: [ln‖q‖, atan2(‖v‖, s) v/‖v‖], so that exp(log(q)) = q. For a negative
/// real q (v = 0, s < 0) the axis is undefined and (π, 0, 0) is returned as vector part.
/// Precondition: q ≠ 0.
[[nodiscard]] Quat log(const Quat& q);
/// Real power q^t = exp(t log q). Precondition: q ≠ 0.
[[nodiscard]] Quat pow(const Quat& q, double t);
/// The representative of ±q with w ≥ 0 (and, when w = 0, the first non-zero of x, y, z positive),
/// so that a rotation has one printed form.
[[nodiscard]] Quat canonical(const Quat& q) noexcept;
/// Angle in [0, π] of the rotation taking unit quaternion q to unit p (sign-insensitive).
[[nodiscard]] double angular_distance(const Quat& q, const Quat& p) noexcept;
/// Largest absolute component difference between q and ±p (the sign giving the smaller value).
[[nodiscard]] double max_abs_difference_up_to_sign(const Quat& q, const Quat& p) noexcept;

}  // namespace kinema::math
