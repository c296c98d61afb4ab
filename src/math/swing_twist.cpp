#include "kinema/math/swing_twist.hpp"

#include <cmath>

#include "kinema/math/quaternion.hpp"

namespace kinema::math {

Quat rotation_between(const Vec3& from, const Vec3& to) noexcept {
  const double nf = from.norm();
  const double nt = to.norm();
  if (!(nf > 0.0) || !(nt > 0.0)) return Quat::Identity();
  const Vec3 a = from / nf;
  const Vec3 b = to / nt;
  const double d = a.dot(b);
  if (d < -1.0 + 1e-12) {
    // Opposite: half-turn about a perpendicular. Cross with the axis least aligned with a.
    Vec3 helper = Vec3::UnitX();
    if (std::abs(a.x()) > std::abs(a.y()) || std::abs(a.x()) > std::abs(a.z())) {
      helper = std::abs(a.y()) < std::abs(a.z()) ? Vec3::UnitY() : Vec3::UnitZ();
    }
    const Vec3 axis = a.cross(helper).normalized();
    return {0.0, axis.x(), axis.y(), axis.z()};
  }
  // Half-way vector construction: q = [1 + d, a × b] normalised; accurate for small angles.
  const Vec3 c = a.cross(b);
  return Quat(1.0 + d, c.x(), c.y(), c.z()).normalized();
}

SwingTwist swing_twist(const Quat& q, const Vec3& axis) noexcept {
  const Vec3 n = axis.normalized();
  const Vec3 projection = q.vec().dot(n) * n;
  Quat twist(q.w(), projection.x(), projection.y(), projection.z());
  const double tn = twist.coeffs().norm();
  if (tn < 1e-14) return {q, Quat::Identity()};
  twist.coeffs() /= tn;
  return {multiply(q, conjugate(twist)), twist};
}

double twist_angle(const Quat& q, const Vec3& axis) noexcept {
  const Vec3 n = axis.normalized();
  const double along = q.vec().dot(n);
  double angle = 2.0 * std::atan2(along, q.w());
  return angle > kPi ? angle - kTwoPi : (angle <= -kPi ? angle + kTwoPi : angle);
}

}  // namespace kinema::math
