#include "kinema/math/rotation_matrix.hpp"

#include <Eigen/SVD>
#include <cmath>

#include "kinema/math/quaternion.hpp"

namespace kinema::math {

Mat3 matrix_from_quat(const Quat& q) {
  const Quat u = normalized(q);
  const double w = u.w(), x = u.x(), y = u.y(), z = u.z();
  const double xx = x * x, yy = y * y, zz = z * z;
  const double xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
  Mat3 m;
  m << 1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),  //
      2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),   //
      2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy);
  return m;
}

Quat quat_from_matrix(const Mat3& m) noexcept {
  // Shepperd (1978): pick the largest of 4w², 4x², 4y², 4z² to divide by.
  const double trace = m.trace();
  const double d0 = m(0, 0), d1 = m(1, 1), d2 = m(2, 2);
  Quat q;
  if (trace >= d0 && trace >= d1 && trace >= d2) {
    const double r = std::sqrt(1.0 + trace);
    const double s = 0.5 / r;
    q = Quat(0.5 * r, (m(2, 1) - m(1, 2)) * s, (m(0, 2) - m(2, 0)) * s, (m(1, 0) - m(0, 1)) * s);
  } else if (d0 >= d1 && d0 >= d2) {
    const double r = std::sqrt(1.0 + d0 - d1 - d2);
    const double s = 0.5 / r;
    q = Quat((m(2, 1) - m(1, 2)) * s, 0.5 * r, (m(0, 1) + m(1, 0)) * s, (m(0, 2) + m(2, 0)) * s);
  } else if (d1 >= d2) {
    const double r = std::sqrt(1.0 + d1 - d0 - d2);
    const double s = 0.5 / r;
    q = Quat((m(0, 2) - m(2, 0)) * s, (m(0, 1) + m(1, 0)) * s, 0.5 * r, (m(1, 2) + m(2, 1)) * s);
  } else {
    const double r = std::sqrt(1.0 + d2 - d0 - d1);
    const double s = 0.5 / r;
    q = Quat((m(1, 0) - m(0, 1)) * s, (m(0, 2) + m(2, 0)) * s, (m(1, 2) + m(2, 1)) * s, 0.5 * r);
  }
  const double n = q.coeffs().norm();
  if (!(n > 0.0) || !std::isfinite(n)) return Quat::Identity();
  return canonical(scale(q, 1.0 / n));
}

bool is_rotation_matrix(const Mat3& m, double tolerance) noexcept {
  if (!m.allFinite()) return false;
  const double err = (m.transpose() * m - Mat3::Identity()).cwiseAbs().maxCoeff();
  return err <= tolerance && m.determinant() > 0.0;
}

Mat3 orthonormalize(const Mat3& m) noexcept {
  const Eigen::JacobiSVD<Mat3> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 u = svd.matrixU();
  const Mat3 v = svd.matrixV();
  Vec3 d(1.0, 1.0, (u * v.transpose()).determinant() < 0.0 ? -1.0 : 1.0);
  return u * d.asDiagonal() * v.transpose();
}

Mat3 orthonormalize_gram_schmidt(const Mat3& m) noexcept {
  const Vec3 x = m.col(0).normalized();
  const Vec3 y = (m.col(1) - x.dot(m.col(1)) * x).normalized();
  Mat3 r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = x.cross(y);
  return r;
}

}  // namespace kinema::math
