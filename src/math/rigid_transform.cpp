#include "kinema/math/rigid_transform.hpp"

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

}  // namespace kinema::math
