#include "kinema/math/axis_angle.hpp"

#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {

Quat quat_from_axis_angle(const AxisAngle& axis_angle) noexcept {
  const double n = axis_angle.axis.norm();
  if (n == 0.0 || !std::isfinite(n)) return Quat::Identity();
  const double half = 0.5 * axis_angle.angle;
  const Vec3 v = (std::sin(half) / n) * axis_angle.axis;
  return {std::cos(half), v.x(), v.y(), v.z()};
}

AxisAngle axis_angle_from_quat(const Quat& q) {
  const Quat u = canonical(normalized(q));
  const double vn = u.vec().norm();
  if (vn == 0.0) return {Vec3::UnitX(), 0.0};
  return {u.vec() / vn, 2.0 * std::atan2(vn, u.w())};
}

Quat quat_from_rotvec(const Vec3& rotvec) noexcept {
  const double theta = rotvec.norm();
  const double half = 0.5 * theta;
  double k;  // sin(θ/2)/θ
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    k = 0.5 - t2 / 48.0 + t2 * t2 / 3840.0;
  } else {
    k = std::sin(half) / theta;
  }
  const Vec3 v = k * rotvec;
  return {std::cos(half), v.x(), v.y(), v.z()};
}

Vec3 rotvec_from_quat(const Quat& q) {
  const Quat u = canonical(normalized(q));
  const double vn = u.vec().norm();
  if (vn == 0.0) return Vec3::Zero();
  // atan2 keeps full relative accuracy both near 0 (vn → 0) and near π (w → 0).
  const double angle = 2.0 * std::atan2(vn, u.w());
  return (angle / vn) * u.vec();
}

Mat3 skew(const Vec3& v) noexcept {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

Mat3 matrix_from_rotvec(const Vec3& rotvec) noexcept {
  const double theta = rotvec.norm();
  double a;  // sin θ / θ
  double b;  // (1 − cos θ) / θ²
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    a = 1.0 - t2 / 6.0;
    b = 0.5 - t2 / 24.0;
  } else {
    a = std::sin(theta) / theta;
    const double s = std::sin(0.5 * theta);
    b = 2.0 * s * s / (theta * theta);
  }
  const Mat3 k = skew(rotvec);
  return Mat3::Identity() + a * k + b * k * k;
}

}  // namespace kinema::math
