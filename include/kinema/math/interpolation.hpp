#pragma once
/// @file
/// Interpolating key orientations: nlerp, slerp, squad, and angular velocity between keys.
/// All inputs are unit quaternions; results are unit. "Shortest arc" means that of ±q1 the one
/// nearer q0 is used, so the path turns by at most π.

#include <cmath>
#include <numbers>
#include <span>

#include "kinema/math/detail/fast_math.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

namespace detail {
/// slerp for t outside [0, 1] (libm trigonometry; any angle).
[[nodiscard]] Quat slerp_extrapolate(const Quat& q0, const Quat& q1, double t) noexcept;
}  // namespace detail

/// Normalised linear interpolation: normalize((1−t) q0 + t q1) on the shortest arc. Same path as
/// slerp, non-constant speed. If q0 and −q1 … exactly cancel (cannot happen on the shortest arc)
/// q0 is returned.
[[nodiscard]] inline Quat nlerp(const Quat& q0, const Quat& q1, double t) noexcept;

/// Spherical linear interpolation (Shoemake 1985) along the shortest arc, constant angular speed.
/// Computed as cos(tθ) q0 + sin(tθ) q⊥ (q⊥ the unit part of q1 orthogonal to q0), with
/// sin²θ = ‖q1 − q0‖²‖q1 + q0‖²/4 and table-driven trigonometry (docs/math.md): accurate for
/// nearly equal keys (no acos) and for nearly opposite ones. Inline; no allocation. Error ≤ 1e-15
/// per component for t in [0, 1], the keys exactly at t = 0 and 1 (±q1); t outside [0, 1]
/// extrapolates (libm trigonometry).
[[nodiscard]] inline Quat slerp(const Quat& q0, const Quat& q1, double t) noexcept;

/// Batched slerp: out[i] = slerp(q0[i], q1[i], t[i]) for every i, two pairs per vector register (a
/// polynomial kernel, no table; src/math/slerp_batch.cpp). The pose-blending hot path: about 2× the
/// scalar call's speed per pair (docs/PERFORMANCE.md); results agree with it to ~1e-16, not
/// bitwise. Same contract and accuracy as the scalar slerp (≤ 1e-15 per component for unit keys, t
/// in [0, 1]); a t outside [0, 1] extrapolates on the scalar path. The four spans must have one
/// size (asserted); `out` may be `q0` or `q1` itself, but must not overlap them otherwise. No
/// allocation.
void slerp(std::span<const Quat> q0, std::span<const Quat> q1, std::span<const double> t,
           std::span<Quat> out) noexcept;
/// Batched slerp with one t for every pair (blending two poses with one weight).
void slerp(std::span<const Quat> q0, std::span<const Quat> q1, double t,
           std::span<Quat> out) noexcept;

/// Slerp without the shortest-arc flip: interpolates on the great circle from q0 to q1 as given
/// (turns by more than π when q0·q1 < 0). For nearly opposite q0, q1 the plane is undefined and a
/// perpendicular is chosen.
[[nodiscard]] Quat slerp_long(const Quat& q0, const Quat& q1, double t) noexcept;

/// Squad (Shoemake 1987): slerp(slerp(q1, q2, t), slerp(s1, s2, t), 2t(1−t)) on the segment q1→q2,
/// where s1, s2 are the inner control quaternions from squad_control.
[[nodiscard]] Quat squad(const Quat& q1, const Quat& s1, const Quat& s2, const Quat& q2,
                         double t) noexcept;
/// Inner control point at key q_i from its neighbours:
/// s_i = q_i exp(−(log(q_i⁻¹ q_{i+1}) + log(q_i⁻¹ q_{i−1})) / 4). Neighbours are sign-aligned to
/// q_i first. Gives a C¹ curve through uniformly spaced keys.
[[nodiscard]] Quat squad_control(const Quat& previous, const Quat& current,
                                 const Quat& next) noexcept;

/// Flips signs in place so that consecutive quaternions have non-negative dot products (each key
/// then lies on the shortest arc from its predecessor).
void make_continuous(std::span<Quat> keys) noexcept;

/// Constant angular velocity (rad/s) taking q0 to q1 in dt seconds along the shortest arc,
/// expressed in the world frame: ω = 2 log(q1 q0⁻¹) / dt. Precondition: dt > 0.
[[nodiscard]] Vec3 angular_velocity_world(const Quat& q0, const Quat& q1, double dt);
/// The same velocity in the body frame of q0: ω_body = 2 log(q0⁻¹ q1) / dt = q0⁻¹ ω_world q0.
[[nodiscard]] Vec3 angular_velocity_body(const Quat& q0, const Quat& q1, double dt);
/// Integrates a constant world-frame angular velocity for dt seconds: exp(ω dt / 2) q.
[[nodiscard]] Quat integrate_angular_velocity_world(const Quat& q, const Vec3& omega,
                                                    double dt) noexcept;

// ---------------------------------------------------------------------------------------------
// Inline definitions (hot paths).

namespace detail {

// slerp = cos(tθ) q0 + sin(tθ) (q1' − cos θ q0)/sin θ with q1' = ±q1 on q0's side, written as
// α q0 + β q1'. sin²θ = ‖q1 − q0‖² ‖q1 + q0‖² / 4 needs no cos θ first and keeps full relative
// accuracy for small θ (no 1 − cos²θ cancellation); the angle-table index is read from it before
// the square root is done. Precondition: t in [0, 1], q0 and q1 unit.
inline Quat slerp_kernel(const Quat& q0, const Quat& q1, double t) noexcept {
  const Vec4 a = q0.coeffs();
  const Vec4 c = q1.coeffs();
  const double raw = a.dot(c);
  const double d = std::abs(raw);  // cos θ
  const double s_squared = 0.25 * (c - a).squaredNorm() * (c + a).squaredNorm();
  const double s = std::sqrt(s_squared);  // sin θ
  if (!(s > 1e-300)) [[unlikely]]
    return q0;
  const double sign = std::copysign(1.0, raw);
  if (t == 1.0) [[unlikely]]
    return Quat(sign * c);  // exact end key
  const double inv_s = 1.0 / s;
  const SinCos p = sincos_of_scaled_angle(t, split_angle_of_unit(s, d, s_squared));
  const double beta = p.sin * inv_s;
  const double alpha = p.cos - beta * d;
  return Quat(alpha * a + (beta * sign) * c);
}

}  // namespace detail

inline Quat nlerp(const Quat& q0, const Quat& q1, double t) noexcept {
  const double sign = std::copysign(1.0, q0.coeffs().dot(q1.coeffs()));
  const Vec4 v = (1.0 - t) * q0.coeffs() + (sign * t) * q1.coeffs();
  const double n = v.norm();
  if (!(n > 0.0)) return q0;
  return Quat(v / n);
}

inline Quat slerp(const Quat& q0, const Quat& q1, double t) noexcept {
  if (!(t >= 0.0 && t <= 1.0)) [[unlikely]]
    return detail::slerp_extrapolate(q0, q1, t);
  return detail::slerp_kernel(q0, q1, t);
}

}  // namespace kinema::math
