#pragma once
/// @file
/// Rotation matrices: conversion to and from quaternions, checks, and re-orthonormalisation of a
/// drifted matrix. Matrices act on column vectors: v' = R v.

#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

/// R of a unit quaternion (as Eigen's toRotationMatrix). Precondition: ‖q‖ = 1 (checked in debug
/// builds); normalise a quaternion of unknown norm first.
[[nodiscard]] inline Mat3 matrix_from_quat(const Quat& q) noexcept;
/// Unit quaternion (w ≥ 0) of a rotation matrix, by the branch of Shepperd's method that avoids
/// cancellation (largest of w, x, y, z first). For a drifted matrix the result is near-unit but
/// not normalised: orthonormalize() first, or normalise the result. A matrix far from any rotation
/// (no positive pivot, or non-finite) gives the identity.
[[nodiscard]] inline Quat quat_from_matrix(const Mat3& m) noexcept;
/// True when ‖RᵀR − I‖∞ ≤ tolerance and det R > 0.
[[nodiscard]] bool is_rotation_matrix(const Mat3& m, double tolerance = 1e-9) noexcept;
/// The rotation nearest to m in the Frobenius norm (polar decomposition by SVD; U diag(1,1,±1) Vᵀ
/// so the result has det +1). For m with det ≤ 0 the result is still a proper rotation.
[[nodiscard]] Mat3 orthonormalize(const Mat3& m) noexcept;
/// Cheaper repair for a slightly drifted matrix: Gram–Schmidt on the columns x, y, then z = x × y.
[[nodiscard]] Mat3 orthonormalize_gram_schmidt(const Mat3& m) noexcept;

// ---------------------------------------------------------------------------------------------
// Inline definitions (hot paths).

inline Mat3 matrix_from_quat(const Quat& q) noexcept {
  KINEMA_DEBUG_ASSERT(std::abs(q.coeffs().squaredNorm() - 1.0) < 1e-6,
                      "matrix_from_quat needs a unit quaternion");
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double tx = 2.0 * x, ty = 2.0 * y, tz = 2.0 * z;
  const double xx = tx * x, yy = ty * y, zz = tz * z;
  const double xy = tx * y, xz = tx * z, yz = ty * z, wx = tx * w, wy = ty * w, wz = tz * w;
  Mat3 m;
  m(0, 0) = 1.0 - (yy + zz);
  m(0, 1) = xy - wz;
  m(0, 2) = xz + wy;
  m(1, 0) = xy + wz;
  m(1, 1) = 1.0 - (xx + zz);
  m(1, 2) = yz - wx;
  m(2, 0) = xz - wy;
  m(2, 1) = yz + wx;
  m(2, 2) = 1.0 - (xx + yy);
  return m;
}

inline Quat quat_from_matrix(const Mat3& m) noexcept {
  // Shepperd (1978): divide by a large one of 4w², 4x², 4y², 4z² to avoid cancellation. Each
  // branch computes (4·big)·(w, x, y, z) and scales by 1/(4·big) = 0.5/sqrt(r).
  const double trace = m.trace();
  const double d0 = m(0, 0), d1 = m(1, 1), d2 = m(2, 2);
  double w, x, y, z, r;
  if (trace > 0.0) {  // then 4w² = 1 + trace > 1: no cancellation
    r = 1.0 + trace;
    w = r, x = m(2, 1) - m(1, 2), y = m(0, 2) - m(2, 0), z = m(1, 0) - m(0, 1);
  } else if (d0 >= d1 && d0 >= d2) {
    r = 1.0 + d0 - d1 - d2;
    x = r, y = m(0, 1) + m(1, 0), z = m(0, 2) + m(2, 0), w = m(2, 1) - m(1, 2);
  } else if (d1 >= d2) {
    r = 1.0 + d1 - d0 - d2;
    y = r, x = m(0, 1) + m(1, 0), z = m(1, 2) + m(2, 1), w = m(0, 2) - m(2, 0);
  } else {
    r = 1.0 + d2 - d0 - d1;
    z = r, x = m(0, 2) + m(2, 0), y = m(1, 2) + m(2, 1), w = m(1, 0) - m(0, 1);
  }
  if (!(r > 0.0) || !(r < 1e300)) [[unlikely]]
    return Quat::Identity();                              // not a rotation
  const double k = std::copysign(0.5 / std::sqrt(r), w);  // and w ≥ 0
  return {w * k, x * k, y * k, z * k};
}

}  // namespace kinema::math
