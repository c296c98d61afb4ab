#include "kinema/math/rigid_transform.hpp"

#include <cmath>

#include <Eigen/SVD>

#include "kinema/core/assert.hpp"
#include "kinema/math/dual_quaternion.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {

RigidTransform RigidTransform::from_matrix(const Mat4& m) noexcept {
  return {quat_from_matrix(orthonormalize(m.topLeftCorner<3, 3>())), m.topRightCorner<3, 1>()};
}

RigidTransform RigidTransform::from_isometry(const Eigen::Isometry3d& iso) noexcept {
  return from_matrix(iso.matrix());
}

Mat4 RigidTransform::matrix() const noexcept {
  Mat4 m = Mat4::Identity();
  m.topLeftCorner<3, 3>() = matrix_from_quat(rotation);
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Eigen::Isometry3d RigidTransform::isometry() const noexcept { return Eigen::Isometry3d(matrix()); }

Vec3 RigidTransform::apply(const Vec3& point) const noexcept {
  return rotate_unit(rotation, point) + translation;
}

Vec3 RigidTransform::apply_vector(const Vec3& vector) const noexcept {
  return rotate_unit(rotation, vector);
}

RigidTransform RigidTransform::inverse() const noexcept {
  const Quat r = conjugate(rotation);
  return {r, -rotate_unit(r, translation)};
}

RigidTransform RigidTransform::operator*(const RigidTransform& other) const noexcept {
  return {multiply(rotation, other.rotation).normalized(), apply(other.translation)};
}

RigidTransform interpolate(const RigidTransform& a, const RigidTransform& b, double t) noexcept {
  return {slerp(a.rotation, b.rotation, t), (1.0 - t) * a.translation + t * b.translation};
}

RigidTransform interpolate_screw(const RigidTransform& a, const RigidTransform& b,
                                 double t) noexcept {
  // ScLERP: a · (a⁻¹ b)^t in dual-quaternion form, through the screw parameters of a⁻¹ b.
  const RigidTransform delta = a.inverse() * b;
  Quat r = delta.rotation;
  Vec3 translation = delta.translation;
  if (r.w() < 0.0) r.coeffs() = -r.coeffs();
  const double vn = r.vec().norm();
  RigidTransform step;
  if (vn < 1e-12) {
    step = {Quat::Identity(), t * translation};
  } else {
    const double angle = 2.0 * std::atan2(vn, r.w());
    const Vec3 axis = r.vec() / vn;
    const double pitch = axis.dot(translation);  // slide along the axis
    // Point on the screw axis: solve (I − R) c = t⊥ for c ⟂ axis.
    const Vec3 t_perp = translation - pitch * axis;
    const Vec3 c = 0.5 * (t_perp + axis.cross(t_perp) / std::tan(0.5 * angle));
    const Quat rt(Eigen::AngleAxisd(t * angle, axis));
    step.rotation = rt;
    step.translation = c - rotate_unit(rt, c) + t * pitch * axis;
  }
  return a * step;
}

double rotation_distance(const RigidTransform& a, const RigidTransform& b) noexcept {
  return angular_distance(a.rotation, b.rotation);
}

double translation_distance(const RigidTransform& a, const RigidTransform& b) noexcept {
  return (a.translation - b.translation).norm();
}

RigidFit fit_rigid_transform(std::span<const Vec3> points_in_a, std::span<const Vec3> points_in_b) {
  KINEMA_ASSERT(points_in_a.size() == points_in_b.size(),
                "fit_rigid_transform: the two point sets differ in size");
  RigidFit fit;
  const std::size_t n = points_in_a.size();
  if (n == 0) return fit;
  Vec3 centroid_a = Vec3::Zero();
  Vec3 centroid_b = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    centroid_a += points_in_a[i];
    centroid_b += points_in_b[i];
  }
  centroid_a /= static_cast<double>(n);
  centroid_b /= static_cast<double>(n);
  Mat3 h = Mat3::Zero();
  for (std::size_t i = 0; i < n; ++i)
    h += (points_in_a[i] - centroid_a) * (points_in_b[i] - centroid_b).transpose();
  const Eigen::JacobiSVD<Mat3> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  // A mirrored set would be fitted best by a reflection: flip the least significant axis instead.
  Mat3 d = Mat3::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  const Mat3 r = svd.matrixV() * d * svd.matrixU().transpose();
  fit.b_from_a = {Quat(r).normalized(), centroid_b - r * centroid_a};
  double residual = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    residual += (fit.b_from_a.apply(points_in_a[i]) - points_in_b[i]).squaredNorm();
  fit.rms_m = std::sqrt(residual / static_cast<double>(n));
  const auto& s = svd.singularValues();
  fit.degenerate = n < 3 || !(s(1) > 1e-12 * s(0));
  return fit;
}

}  // namespace kinema::math
