#include "kinema/math/quaternion.hpp"

#include <algorithm>
#include <cmath>

#include "kinema/core/assert.hpp"

namespace kinema::math {

double wrap_angle(double angle) noexcept {
  if (angle >= -kPi && angle <= kPi) return angle;
  double r = std::remainder(angle, kTwoPi);  // exact, in [-π, π]
  return r;
}

Quat inverse(const Quat& q) {
  const double n2 = squared_norm(q);
  KINEMA_ASSERT(n2 > 0.0, "inverse of the zero quaternion");
  return scale(conjugate(q), 1.0 / n2);
}

Vec3 rotate(const Quat& q, const Vec3& v) {
  return multiply(multiply(q, pure(v)), inverse(q)).vec();
}

namespace {
// sin(x)/x, accurate for small x.
double sinc(double x) noexcept {
  if (std::abs(x) < 1e-4) {
    const double x2 = x * x;
    return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0);
  }
  return std::sin(x) / x;
}
}  // namespace

Quat exp(const Quat& q) noexcept {
  const double theta = q.vec().norm();
  const double e = std::exp(q.w());
  const Vec3 v = (e * sinc(theta)) * q.vec();
  return {e * std::cos(theta), v.x(), v.y(), v.z()};
}

Quat log(const Quat& q) {
  const double n = norm(q);
  KINEMA_ASSERT(n > 0.0, "logarithm of the zero quaternion");
  const double vn = q.vec().norm();
  if (vn == 0.0) {
    if (q.w() < 0.0) return {std::log(n), kPi, 0.0, 0.0};
    return {std::log(n), 0.0, 0.0, 0.0};
  }
  const double angle = std::atan2(vn, q.w());
  const Vec3 v = (angle / vn) * q.vec();
  return {std::log(n), v.x(), v.y(), v.z()};
}

Quat pow(const Quat& q, double t) { return exp(scale(log(q), t)); }

Quat canonical(const Quat& q) noexcept {
  bool flip = q.w() < 0.0;
  if (q.w() == 0.0) {
    for (double c : {q.x(), q.y(), q.z()}) {
      if (c != 0.0) {
        flip = c < 0.0;
        break;
      }
    }
  }
  return flip ? Quat(-q.coeffs()) : q;
}

double angular_distance(const Quat& q, const Quat& p) noexcept {
  // 4 atan2(‖q − p‖, ‖q + p‖) (twice the 4-D angle) is accurate for small and large angles (unlike
  // acos of the dot).
  const double d = dot(q, p);
  const Vec4 a = q.coeffs();
  const Vec4 b = d < 0.0 ? Vec4(-p.coeffs()) : Vec4(p.coeffs());
  return 4.0 * std::atan2((a - b).norm(), (a + b).norm());
}

double max_abs_difference_up_to_sign(const Quat& q, const Quat& p) noexcept {
  const double plus = (q.coeffs() - p.coeffs()).cwiseAbs().maxCoeff();
  const double minus = (q.coeffs() + p.coeffs()).cwiseAbs().maxCoeff();
  return std::min(plus, minus);
}

}  // namespace kinema::math
