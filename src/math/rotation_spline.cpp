#include "kinema/math/rotation_spline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

Quat exp_vec(const Vec3& v) noexcept { return exp(pure(v)); }
Vec3 log_vec(const Quat& q) { return log(q).vec(); }
// Body-frame log of the relative rotation a⁻¹ b on the shortest arc.
Vec3 relative_log(const Quat& a, const Quat& b) {
  Quat r = multiply(conjugate(a), b);
  if (r.w() < 0.0) r.coeffs() = -r.coeffs();
  return log_vec(r);
}

// The four non-zero cubic B-spline basis values at t for knot span `span` (The NURBS Book, A2.2).
std::array<double, 4> basis(const std::vector<double>& knots, std::size_t span, double t) noexcept {
  std::array<double, 4> n{1.0, 0.0, 0.0, 0.0};
  std::array<double, 4> left{};
  std::array<double, 4> right{};
  for (std::size_t j = 1; j <= 3; ++j) {
    left[j] = t - knots[span + 1 - j];
    right[j] = knots[span + j] - t;
    double saved = 0.0;
    for (std::size_t r = 0; r < j; ++r) {
      const double temp = n[r] / (right[r + 1] + left[j - r]);
      n[r] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    n[j] = saved;
  }
  return n;
}

}  // namespace

core::Result<RotationSpline> RotationSpline::build(std::span<const double> times_s,
                                                   std::span<const Quat> keys,
                                                   const RotationSplineOptions& options) {
  if (keys.size() < 2) {
    return core::invalid_argument(
        fmt::format("a rotation spline needs at least 2 keys, got {}", keys.size()));
  }
  if (times_s.size() != keys.size()) {
    return core::invalid_argument(fmt::format("{} times for {} keys", times_s.size(), keys.size()));
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!std::isfinite(times_s[i]) || (i > 0 && !(times_s[i] > times_s[i - 1]))) {
      return core::invalid_argument(
          fmt::format("key times must be finite and strictly increasing "
                      "(key {} at {} s)",
                      i, times_s[i]));
    }
    const double n = keys[i].coeffs().norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
      return core::invalid_argument(fmt::format("key {} is not a valid rotation (norm {})", i, n));
    }
  }
  RotationSpline s;
  s.kind_ = options.kind;
  s.times_.assign(times_s.begin(), times_s.end());
  std::vector<Quat> p(keys.begin(), keys.end());
  for (Quat& q : p) q.normalize();
  make_continuous(p);
  const std::size_t n = p.size() - 1;  // segments

  if (options.kind == RotationSplineKind::kC1Hermite) {
    std::vector<Vec3> segment_velocity(n);  // body-frame, rad/s
    for (std::size_t i = 0; i < n; ++i) {
      segment_velocity[i] = 2.0 * relative_log(p[i], p[i + 1]) / (s.times_[i + 1] - s.times_[i]);
    }
    std::vector<Vec3> omega(n + 1);
    omega[0] = segment_velocity[0];
    omega[n] = segment_velocity[n - 1];
    for (std::size_t i = 1; i < n; ++i) {
      const double h0 = s.times_[i] - s.times_[i - 1];
      const double h1 = s.times_[i + 1] - s.times_[i];
      omega[i] = (h1 * segment_velocity[i - 1] + h0 * segment_velocity[i]) / (h0 + h1);
    }
    s.control_ = p;
    s.omega_.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const double h = s.times_[i + 1] - s.times_[i];
      const Vec3 w1 = omega[i] * (h / 6.0);
      const Vec3 w3 = omega[i + 1] * (h / 6.0);
      const Quat b1 = multiply(p[i], exp_vec(w1));
      const Quat b2 = multiply(p[i + 1], exp_vec(-w3));
      s.omega_[3 * i] = w1;
      s.omega_[3 * i + 1] = relative_log(b1, b2);
      s.omega_[3 * i + 2] = w3;
    }
    s.key_error_ = 0.0;
    for (std::size_t i = 0; i <= n; ++i) {
      s.key_error_ = std::max(s.key_error_, angular_distance(s.evaluate(s.times_[i]), p[i]));
    }
    return s;
  }

  // kC2BSpline: knots τ[m] = u_{m−3}; u_i = key time i, padded with the end spacings.
  const double h_front = s.times_[1] - s.times_[0];
  const double h_back = s.times_[n] - s.times_[n - 1];
  s.knots_.resize(n + 7);
  for (std::size_t m = 0; m < n + 7; ++m) {
    const auto i = static_cast<std::ptrdiff_t>(m) - 3;
    if (i < 0) {
      s.knots_[m] = s.times_[0] + static_cast<double>(i) * h_front;
    } else if (i > static_cast<std::ptrdiff_t>(n)) {
      s.knots_[m] = s.times_[n] + static_cast<double>(i - static_cast<std::ptrdiff_t>(n)) * h_back;
    } else {
      s.knots_[m] = s.times_[static_cast<std::size_t>(i)];
    }
  }
  // Control m ↔ key m − 1; ends reflected (c₋₁ = c₀ c₁⁻¹ c₀), the rotation analogue of a natural
  // end.
  s.control_.resize(n + 3);
  for (std::size_t i = 0; i <= n; ++i) s.control_[i + 1] = p[i];
  auto reflect_ends = [&s, n] {
    s.control_[0] = multiply(s.control_[1], multiply(conjugate(s.control_[2]), s.control_[1]));
    s.control_[n + 2] =
        multiply(s.control_[n + 1], multiply(conjugate(s.control_[n]), s.control_[n + 1]));
  };
  auto refresh_omega = [&s] {
    s.omega_.resize(s.control_.size());
    s.omega_[0] = Vec3::Zero();
    for (std::size_t m = 1; m < s.control_.size(); ++m) {
      if (dot(s.control_[m - 1], s.control_[m]) < 0.0) s.control_[m].coeffs() *= -1.0;
      s.omega_[m] = relative_log(s.control_[m - 1], s.control_[m]);
    }
  };
  reflect_ends();
  refresh_omega();
  double worst = INFINITY;
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    worst = 0.0;
    // Gauss–Seidel sweep: move each control by the rotation that would put its key in place.
    for (std::size_t i = 0; i <= n; ++i) {
      const Quat v = s.evaluate(s.times_[i]);
      Quat correction = multiply(conjugate(v), p[i]);
      if (correction.w() < 0.0) correction.coeffs() *= -1.0;
      worst = std::max(worst, 2.0 * log_vec(correction).norm());
      s.control_[i + 1] = multiply(s.control_[i + 1], correction).normalized();
      reflect_ends();
      refresh_omega();
    }
    if (worst <= options.tolerance) break;
  }
  s.key_error_ = 0.0;
  for (std::size_t i = 0; i <= n; ++i) {
    s.key_error_ = std::max(s.key_error_, angular_distance(s.evaluate(s.times_[i]), p[i]));
  }
  if (!(s.key_error_ <= std::max(1e-9, options.tolerance))) {
    return core::numerical_error(
        fmt::format("the C2 rotation spline did not converge (key error {:.3g} "
                    "rad); keys may be too far apart",
                    s.key_error_));
  }
  return s;
}

Quat RotationSpline::evaluate(double t) const noexcept {
  const std::size_t n = times_.size() - 1;
  t = std::clamp(t, times_.front(), times_.back());
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  std::size_t segment = static_cast<std::size_t>(it - times_.begin());
  segment = segment == 0 ? 0 : std::min(segment - 1, n - 1);
  return kind_ == RotationSplineKind::kC1Hermite ? evaluate_hermite(segment, t)
                                                 : evaluate_bspline(segment, t);
}

Quat RotationSpline::evaluate_hermite(std::size_t segment, double t) const noexcept {
  const double u = (t - times_[segment]) / (times_[segment + 1] - times_[segment]);
  const double v = 1.0 - u;
  const double b1 = 1.0 - v * v * v;
  const double b2 = u * u * (3.0 - 2.0 * u);
  const double b3 = u * u * u;
  const Vec3* w = &omega_[3 * segment];
  return multiply(multiply(multiply(control_[segment], exp_vec(b1 * w[0])), exp_vec(b2 * w[1])),
                  exp_vec(b3 * w[2]));
}

Quat RotationSpline::evaluate_bspline(std::size_t segment, double t) const noexcept {
  const std::array<double, 4> b = basis(knots_, segment + 3, t);
  // Cumulative basis: B̃_l = Σ_{r ≥ l} B_r over the four non-zero functions (m = segment … +3).
  const double c3 = b[3];
  const double c2 = b[2] + c3;
  const double c1 = b[1] + c2;
  Quat q = control_[segment];
  q = multiply(q, exp_vec(c1 * omega_[segment + 1]));
  q = multiply(q, exp_vec(c2 * omega_[segment + 2]));
  q = multiply(q, exp_vec(c3 * omega_[segment + 3]));
  return q.normalized();
}

Vec3 RotationSpline::angular_velocity_world(double t) const noexcept {
  const double h = 1e-5 * std::max(1.0, back_time() - front_time());
  const double t0 = std::max(front_time(), t - h);
  const double t1 = std::min(back_time(), t + h);
  return math::angular_velocity_world(evaluate(t0), evaluate(t1), t1 - t0);
}

}  // namespace kinema::math
