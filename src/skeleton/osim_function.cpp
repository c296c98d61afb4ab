#include "kinema/skeleton/osim_function.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace kinema::skeleton {
namespace {

core::Result<void> check_knots(const std::vector<double>& x, const std::vector<double>& y,
                               std::string_view what) {
  if (x.size() != y.size()) {
    return core::invalid_argument(fmt::format(
        "a {} needs as many y values as x values (x has {}, y {})", what, x.size(), y.size()));
  }
  if (x.size() < 2) {
    return core::invalid_argument(
        fmt::format("a {} needs at least 2 points, it has {}", what, x.size()));
  }
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      return core::invalid_argument(
          fmt::format("a {} has a value that is not finite at point {}", what, i + 1));
    }
    if (i > 0 && !(x[i] > x[i - 1])) {
      return core::invalid_argument(
          fmt::format("a {} needs strictly increasing x; x[{}] = {} follows x[{}] = {}", what,
                      i + 1, x[i], i, x[i - 1]));
    }
  }
  return core::ok();
}

// The interval [x[k], x[k+1]] holding t (x[0] ≤ t ≤ x[n-1]).
std::size_t interval_of(const std::vector<double>& x, double t) noexcept {
  const auto it = std::upper_bound(x.begin(), x.end(), t);
  const auto k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - x.begin() - 1, 0));
  return std::min(k, x.size() - 2);
}

struct ValueAndSlope {
  double value;
  double slope;
};

ValueAndSlope evaluate_spline(const OsimSpline& s, double t) noexcept {
  const std::size_t n = s.x.size();
  // Outside the knots: the tangent line at the end knot.
  if (t < s.x.front()) return {s.y.front() + (t - s.x.front()) * s.b.front(), s.b.front()};
  if (t > s.x.back()) return {s.y.back() + (t - s.x.back()) * s.b.back(), s.b.back()};
  if (n == 2) {
    return {s.y[0] + (t - s.x[0]) * s.b[0], s.b[0]};
  }
  const std::size_t k = interval_of(s.x, t);
  const double dt = t - s.x[k];
  return {s.y[k] + dt * (s.b[k] + dt * (s.c[k] + dt * s.d[k])),
          s.b[k] + dt * (2.0 * s.c[k] + 3.0 * dt * s.d[k])};
}

ValueAndSlope evaluate_linear_pieces(const OsimPiecewiseLinear& p, double t) noexcept {
  const std::size_t k =
      t < p.x.front() ? 0 : (t > p.x.back() ? p.x.size() - 2 : interval_of(p.x, t));
  const double slope = (p.y[k + 1] - p.y[k]) / (p.x[k + 1] - p.x[k]);
  return {p.y[k] + (t - p.x[k]) * slope, slope};
}

ValueAndSlope evaluate_polynomial(const OsimPolynomial& p, double t) noexcept {
  // Horner for the value and, alongside, for the derivative.
  double v = 0.0;
  double dv = 0.0;
  for (double c : p.coefficients) {
    dv = dv * t + v;
    v = v * t + c;
  }
  return {v, dv};
}

ValueAndSlope evaluate(const OsimFunctionShape& shape, double t) noexcept {
  struct Visitor {
    double t;
    ValueAndSlope operator()(const OsimConstant& c) const noexcept { return {c.value, 0.0}; }
    ValueAndSlope operator()(const OsimLinear& l) const noexcept {
      return {l.slope * t + l.intercept, l.slope};
    }
    ValueAndSlope operator()(const OsimSpline& s) const noexcept { return evaluate_spline(s, t); }
    ValueAndSlope operator()(const OsimPiecewiseLinear& p) const noexcept {
      return evaluate_linear_pieces(p, t);
    }
    ValueAndSlope operator()(const OsimPolynomial& p) const noexcept {
      return evaluate_polynomial(p, t);
    }
  };
  return std::visit(Visitor{t}, shape);
}

}  // namespace

core::Result<OsimSpline> make_osim_spline(std::vector<double> x, std::vector<double> y,
                                          OsimSplineKind kind) {
  KINEMA_TRY(
      check_knots(x, y, kind == OsimSplineKind::kSimmSpline ? "SimmSpline" : "NaturalCubicSpline"));
  const std::size_t n = x.size();
  OsimSpline s{kind,
               std::move(x),
               std::move(y),
               std::vector<double>(n, 0.0),
               std::vector<double>(n, 0.0),
               std::vector<double>(n, 0.0)};
  const std::vector<double>& xs = s.x;
  const std::vector<double>& ys = s.y;
  if (n == 2) {
    const double slope = (ys[1] - ys[0]) / (xs[1] - xs[0]);
    s.b[0] = s.b[1] = slope;
    return s;
  }
  // Unknowns sigma[i] = f''(x[i]) / 6. Interior rows: continuity of f'; the two end rows ask the
  // third derivative of the end intervals to equal that of the cubic through the four end knots
  // (a third divided difference), or 0 with only three knots.
  std::vector<double> h(n - 1);
  std::vector<double> slope(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = xs[i + 1] - xs[i];
    slope[i] = (ys[i + 1] - ys[i]) / h[i];
  }
  std::vector<double> diag(n);
  std::vector<double> upper(n, 0.0);  // row i: coefficient of sigma[i+1]
  std::vector<double> lower(n, 0.0);  // row i: coefficient of sigma[i-1]
  std::vector<double> rhs(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    lower[i] = h[i - 1];
    diag[i] = 2.0 * (h[i - 1] + h[i]);
    upper[i] = h[i];
    rhs[i] = slope[i] - slope[i - 1];
  }
  diag[0] = -h[0];
  upper[0] = h[0];
  diag[n - 1] = -h[n - 2];
  lower[n - 1] = h[n - 2];
  if (n > 3) {
    const double third_first =
        ((slope[2] - slope[1]) / (xs[3] - xs[1]) - (slope[1] - slope[0]) / (xs[2] - xs[0])) /
        (xs[3] - xs[0]);
    const double third_last = ((slope[n - 2] - slope[n - 3]) / (xs[n - 1] - xs[n - 3]) -
                               (slope[n - 3] - slope[n - 4]) / (xs[n - 2] - xs[n - 4])) /
                              (xs[n - 1] - xs[n - 4]);
    rhs[0] = h[0] * h[0] * third_first;
    rhs[n - 1] = -h[n - 2] * h[n - 2] * third_last;
  }
  // Tridiagonal elimination without pivoting, as FMM solve this system.
  for (std::size_t i = 1; i < n; ++i) {
    const double m = lower[i] / diag[i - 1];
    diag[i] -= m * upper[i - 1];
    rhs[i] -= m * rhs[i - 1];
  }
  std::vector<double> sigma(n);
  sigma[n - 1] = rhs[n - 1] / diag[n - 1];
  for (std::size_t j = n - 1; j-- > 0;) sigma[j] = (rhs[j] - upper[j] * sigma[j + 1]) / diag[j];
  for (std::size_t i = 0; i + 1 < n; ++i) {
    s.b[i] = slope[i] - h[i] * (sigma[i + 1] + 2.0 * sigma[i]);
    s.c[i] = 3.0 * sigma[i];
    s.d[i] = (sigma[i + 1] - sigma[i]) / h[i];
  }
  s.b[n - 1] = slope[n - 2] + h[n - 2] * (sigma[n - 2] + 2.0 * sigma[n - 1]);
  s.c[n - 1] = 3.0 * sigma[n - 1];
  s.d[n - 1] = s.d[n - 2];
  return s;
}

core::Result<OsimPiecewiseLinear> make_osim_piecewise_linear(std::vector<double> x,
                                                             std::vector<double> y) {
  KINEMA_TRY(check_knots(x, y, "PiecewiseLinearFunction"));
  return OsimPiecewiseLinear{std::move(x), std::move(y)};
}

double value(const OsimFunction& f, double x) noexcept {
  return f.scale * evaluate(f.shape, x).value;
}

double derivative(const OsimFunction& f, double x) noexcept {
  return f.scale * evaluate(f.shape, x).slope;
}

std::string_view osim_function_name(const OsimFunction& f) noexcept {
  struct Visitor {
    std::string_view operator()(const OsimConstant&) const noexcept { return "Constant"; }
    std::string_view operator()(const OsimLinear&) const noexcept { return "LinearFunction"; }
    std::string_view operator()(const OsimSpline& s) const noexcept {
      return s.kind == OsimSplineKind::kSimmSpline ? "SimmSpline" : "NaturalCubicSpline";
    }
    std::string_view operator()(const OsimPiecewiseLinear&) const noexcept {
      return "PiecewiseLinearFunction";
    }
    std::string_view operator()(const OsimPolynomial&) const noexcept {
      return "PolynomialFunction";
    }
  };
  return std::visit(Visitor{}, f.shape);
}

}  // namespace kinema::skeleton
