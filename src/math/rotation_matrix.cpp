#include "kinema/math/rotation_matrix.hpp"

#include <cmath>

#include <Eigen/SVD>

#include "kinema/math/quaternion.hpp"

namespace kinema::math {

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
