#pragma once
/// @file
/// Rotation matrices: conversion to and from quaternions, checks, and re-orthonormalisation of a
/// drifted matrix. Matrices act on column vectors: v' = R v.

#include "kinema/math/types.hpp"

namespace kinema::math {

/// R of a non-zero quaternion (q is normalised first). Precondition: q ≠ 0.
[[nodiscard]] Mat3 matrix_from_quat(const Quat& q);
/// Unit quaternion (w ≥ 0) of a rotation matrix, by the branch of Shepperd's method that avoids
/// cancellation (largest of w, x, y, z first). A drifted input is tolerated: the result is the
/// quaternion of a nearby rotation, normalised.
[[nodiscard]] Quat quat_from_matrix(const Mat3& m) noexcept;
/// True when ‖RᵀR − I‖∞ ≤ tolerance and det R > 0.
[[nodiscard]] bool is_rotation_matrix(const Mat3& m, double tolerance = 1e-9) noexcept;
/// The rotation nearest to m in the Frobenius norm (polar decomposition by SVD; U diag(1,1,±1) Vᵀ
/// so the result has det +1). For m with det ≤ 0 the result is still a proper rotation.
[[nodiscard]] Mat3 orthonormalize(const Mat3& m) noexcept;
/// Cheaper repair for a slightly drifted matrix: Gram–Schmidt on the columns x, y, then z = x × y.
[[nodiscard]] Mat3 orthonormalize_gram_schmidt(const Mat3& m) noexcept;

}  // namespace kinema::math
