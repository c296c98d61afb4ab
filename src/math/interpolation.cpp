#include "kinema/math/interpolation.hpp"

#include <cmath>

#include "kinema/core/assert.hpp"
#include "fast_trig.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

// Common kernel: q0 unit, q1 unit with q0·q1 ≥ 0 already arranged.
template <class SinCosFn, class Atan2Fn>
inline Quat slerp_kernel(const Vec4& a, const Vec4& b, double d, double t, SinCosFn sincos_fn,
                         Atan2Fn atan2_fn) noexcept {
  const Vec4 perp = b - d * a;
  const double s = perp.norm();  // sin θ, accurate also for small θ
  if (s < 1e-300) return Quat(a);
  const double theta = atan2_fn(s, d);
  const auto [sin_t, cos_t] = sincos_fn(t * theta);
  return Quat(cos_t * a + (sin_t / s) * perp);
}

struct LibmSinCos {
  detail::SinCos operator()(double x) const noexcept { return {std::sin(x), std::cos(x)}; }
};
struct LibmAtan2 {
  double operator()(double y, double x) const noexcept { return std::atan2(y, x); }
};

}  // namespace

Quat nlerp(const Quat& q0, const Quat& q1, double t) noexcept {
  const double sign = dot(q0, q1) < 0.0 ? -1.0 : 1.0;
  const Vec4 v = (1.0 - t) * q0.coeffs() + (sign * t) * q1.coeffs();
  const double n = v.norm();
  if (n == 0.0) return q0;
  return Quat(v / n);
}

Quat slerp(const Quat& q0, const Quat& q1, double t) noexcept {
  double d = dot(q0, q1);
  Vec4 b = q1.coeffs();
  if (d < 0.0) {
    d = -d;
    b = -b;
  }
  if (t >= 0.0 && t <= 1.0) {
    // tθ lies in [0, π/2]: the polynomial kernels are accurate to a few ulp there.
    return slerp_kernel(q0.coeffs(), b, d, t, detail::sincos_half_pi<9>,
                        detail::atan2_first_quadrant<12>);
  }
  return slerp_kernel(q0.coeffs(), b, d, t, LibmSinCos{}, LibmAtan2{});
}

Quat slerp_fast(const Quat& q0, const Quat& q1, double t) noexcept {
  if (!(t >= 0.0 && t <= 1.0)) return slerp(q0, q1, t);
  double d = dot(q0, q1);
  Vec4 b = q1.coeffs();
  if (d < 0.0) {
    d = -d;
    b = -b;
  }
  return slerp_kernel(q0.coeffs(), b, d, t, detail::sincos_half_pi<6>,
                      detail::atan2_first_quadrant<6>);
}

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
