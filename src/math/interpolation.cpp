#include "kinema/math/interpolation.hpp"

#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace detail {

Quat slerp_extrapolate(const Quat& q0, const Quat& q1, double t) noexcept {
  const Vec4 a = q0.coeffs();
  const double raw = a.dot(q1.coeffs());
  const Vec4 b = std::copysign(1.0, raw) * q1.coeffs();
  const double d = std::abs(raw);
  const Vec4 perp = b - d * a;
  const double s = perp.norm();
  if (!(s > 1e-300)) return q0;
  const double theta = std::atan2(s, d);
  return Quat(std::cos(t * theta) * a + (std::sin(t * theta) / s) * perp);
}

}  // namespace detail

Quat slerp_long(const Quat& q0, const Quat& q1, double t) noexcept {
  const Vec4 a = q0.coeffs();
  const double d = a.dot(q1.coeffs());
  Vec4 perp = q1.coeffs() - d * a;
  double s = perp.norm();
  if (s < 1e-12) {
    // Equal or opposite: any great circle through q0 works; take q0 · k rotated into 4D.
    perp = Vec4(-a[1], a[0], -a[3], a[2]);  // orthogonal to a for any a
    s = perp.norm();
    if (d > 0.0) return Quat(a);
  }
  const double theta = std::atan2(s, d);
  return Quat(std::cos(t * theta) * a + (std::sin(t * theta) / s) * perp).normalized();
}

Quat squad(const Quat& q1, const Quat& s1, const Quat& s2, const Quat& q2, double t) noexcept {
  // The inner slerps must not flip: squad's control points are already on the right side, and
  // flipping one of them would break continuity, so use the long form for the outer pair.
  const Quat a = slerp_long(q1, q2, t);
  const Quat b = slerp_long(s1, s2, t);
  return slerp_long(a, b, 2.0 * t * (1.0 - t));
}

Quat squad_control(const Quat& previous, const Quat& current, const Quat& next) noexcept {
  const Quat p = dot(previous, current) < 0.0 ? Quat(-previous.coeffs()) : previous;
  const Quat n = dot(next, current) < 0.0 ? Quat(-next.coeffs()) : next;
  const Quat inv = conjugate(current);
  const Quat sum = add(log(multiply(inv, n)), log(multiply(inv, p)));
  return normalized(multiply(current, exp(scale(sum, -0.25))));
}

void make_continuous(std::span<Quat> keys) noexcept {
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (dot(keys[i - 1], keys[i]) < 0.0) keys[i].coeffs() = -keys[i].coeffs();
  }
}

Vec3 angular_velocity_world(const Quat& q0, const Quat& q1, double dt) {
  KINEMA_ASSERT(dt > 0.0, "angular velocity needs dt > 0");
  Quat r = multiply(q1, conjugate(q0));
  if (r.w() < 0.0) r.coeffs() = -r.coeffs();
  return (2.0 / dt) * log(r).vec();
}

Vec3 angular_velocity_body(const Quat& q0, const Quat& q1, double dt) {
  KINEMA_ASSERT(dt > 0.0, "angular velocity needs dt > 0");
  Quat r = multiply(conjugate(q0), q1);
  if (r.w() < 0.0) r.coeffs() = -r.coeffs();
  return (2.0 / dt) * log(r).vec();
}

Quat integrate_angular_velocity_world(const Quat& q, const Vec3& omega, double dt) noexcept {
  return multiply(exp(pure(0.5 * dt * omega)), q).normalized();
}

}  // namespace kinema::math
