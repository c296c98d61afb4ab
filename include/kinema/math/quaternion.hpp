#pragma once
/// @file
/// Quaternion algebra as the lecture defines it, on Eigen::Quaterniond (Hamilton convention).
///
/// A quaternion q = [s, v] has scalar part s = w and vector part v = (x, y, z). The product is
///   [s1, v1][s2, v2] = [s1 s2 − v1·v2,  s1 v2 + s2 v1 + v1 × v2]
/// (the same as Eigen's `operator*`). A unit quaternion q rotates a vector v (as the pure quaternion
/// [0, v]) by v' = q v q⁻¹. Chaining: Rot_q(Rot_p(v)) = Rot_{q p}(v) — the rotation applied first
/// stands on the *right*, exactly like matrices acting on column vectors.
///
/// Functions here accept any quaternion unless they say "unit"; those that divide by the norm
/// require a non-zero quaternion (a broken contract trips KINEMA_ASSERT).

#include "kinema/math/types.hpp"

namespace kinema::math {

/// q + p, component-wise (Eigen has no quaternion addition).
[[nodiscard]] Quat add(const Quat& q, const Quat& p) noexcept;
/// q − p, component-wise.
[[nodiscard]] Quat subtract(const Quat& q, const Quat& p) noexcept;
/// s q, component-wise scaling by a real number.
[[nodiscard]] Quat scale(const Quat& q, double s) noexcept;
/// Four-dimensional dot product w1 w2 + v1·v2. For unit q, p: cos of half the angle between them.
[[nodiscard]] double dot(const Quat& q, const Quat& p) noexcept;
/// The Hamilton product q p, written out as the lecture's formula (equals Eigen's q * p).
[[nodiscard]] Quat multiply(const Quat& q, const Quat& p) noexcept;
/// Conjugate q̄ = [s, −v].
[[nodiscard]] Quat conjugate(const Quat& q) noexcept;
/// Squared norm s² + v·v.
[[nodiscard]] double squared_norm(const Quat& q) noexcept;
/// Norm ‖q‖ = sqrt(s² + v·v), computed without overflow for huge components.
[[nodiscard]] double norm(const Quat& q) noexcept;
/// Inverse of any non-zero quaternion: q⁻¹ = q̄ / ‖q‖². Precondition: q ≠ 0.
[[nodiscard]] Quat inverse(const Quat& q);
/// q / ‖q‖. Precondition: q ≠ 0.
[[nodiscard]] Quat normalized(const Quat& q);
/// True when | ‖q‖ − 1 | ≤ tolerance.
[[nodiscard]] bool is_unit(const Quat& q, double tolerance = 1e-9) noexcept;
/// The pure quaternion [0, v] that stands for a point or vector.
[[nodiscard]] Quat pure(const Vec3& v) noexcept;
/// Rotation of v by any non-zero q: the vector part of q [0, v] q⁻¹. ‖result‖ = ‖v‖.
/// Precondition: q ≠ 0.
[[nodiscard]] Vec3 rotate(const Quat& q, const Vec3& v);
/// Rotation of v by a unit quaternion (fast path: v + 2 w (u × v) + 2 u × (u × v), 15 multiplies).
/// No check that q is unit.
[[nodiscard]] Vec3 rotate_unit(const Quat& q, const Vec3& v) noexcept;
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
