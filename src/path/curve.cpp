#include "kinema/path/curve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace kinema::path {
namespace {

using math::Vec3;
using math::Vec4;

constexpr int kMaxDegree = 7;

// One cubic segment in power form over local t ∈ [0, 1]: a + b t + c t² + d t³.
struct Cubic {
  Vec3 a, b, c, d;
};

Cubic from_hermite(const Vec3& p0, const Vec3& p1, const Vec3& m0, const Vec3& m1) {
  return {p0, m0, 3.0 * (p1 - p0) - 2.0 * m0 - m1, 2.0 * (p0 - p1) + m0 + m1};
}

bool all_finite(const std::vector<Vec3>& points) {
  return std::all_of(points.begin(), points.end(), [](const Vec3& p) { return p.allFinite(); });
}

}  // namespace

struct Curve::Impl {
  CurveType type = CurveType::kPolyline;
  std::vector<Cubic> cubics;  // piecewise types
  // NURBS: homogeneous control points (w·P, w), knots, degree.
  int degree = 0;
  std::vector<Vec4> control;
  std::vector<double> knots;
  double u0 = 0.0, u1 = 1.0;
  std::vector<double> breaks;
  // Helix: centre, radius, the plane's axes, the axis and the rise per radian.
  Vec3 centre = Vec3::Zero(), x_axis = Vec3::UnitX(), y_axis = Vec3::UnitY(),
       z_axis = Vec3::UnitZ();
  double radius = 1.0, rise = 0.0;

  [[nodiscard]] CurvePoint evaluate_piecewise(double u) const noexcept;
  [[nodiscard]] CurvePoint evaluate_nurbs(double u) const noexcept;
  [[nodiscard]] CurvePoint evaluate_helix(double u) const noexcept {
    u = std::clamp(u, u0, u1);
    const double c = std::cos(u), s = std::sin(u);
    const Vec3 radial = c * x_axis + s * y_axis, tangential = -s * x_axis + c * y_axis;
    return {centre + radius * radial + (rise * u) * z_axis, radius * tangential + rise * z_axis,
            -radius * radial, -radius * tangential};
  }
};

namespace {

std::shared_ptr<Curve::Impl> piecewise(CurveType type, std::vector<Cubic> cubics) {
  auto impl = std::make_shared<Curve::Impl>();
  impl->type = type;
  impl->u0 = 0.0;
  impl->u1 = static_cast<double>(cubics.size());
  for (std::size_t i = 1; i < cubics.size(); ++i) impl->breaks.push_back(static_cast<double>(i));
  impl->cubics = std::move(cubics);
  return impl;
}

}  // namespace

CurvePoint Curve::Impl::evaluate_piecewise(double u) const noexcept {
  const double clamped = std::clamp(u, u0, u1);
  const auto i = std::min(static_cast<std::size_t>(clamped), cubics.size() - 1);
  const double t = clamped - static_cast<double>(i);
  const Cubic& k = cubics[i];
  CurvePoint p;
  p.position = k.a + t * (k.b + t * (k.c + t * k.d));
  p.d1 = k.b + t * (2.0 * k.c + 3.0 * t * k.d);
  p.d2 = 2.0 * k.c + 6.0 * t * k.d;
  p.d3 = 6.0 * k.d;
  return p;
}

CurvePoint Curve::Impl::evaluate_nurbs(double u) const noexcept {
  const int p = degree;
  const int n = static_cast<int>(control.size()) - 1;
  u = std::clamp(u, u0, u1);
  // Knot span (Piegl & Tiller A2.1): knots[span] ≤ u < knots[span + 1], the last span at u1.
  int span = n;
  if (u < knots[static_cast<std::size_t>(n + 1)]) {
    const auto it = std::upper_bound(knots.begin() + p, knots.begin() + n + 1, u);
    span = static_cast<int>(it - knots.begin()) - 1;
  }
  // Basis functions and their derivatives (A2.3), up to the third.
  const int derivatives = std::min(3, p);
  std::array<std::array<double, kMaxDegree + 1>, kMaxDegree + 1> ndu{};
  std::array<double, kMaxDegree + 1> left{}, right{};
  ndu[0][0] = 1.0;
  const auto knot = [&](int i) { return knots[static_cast<std::size_t>(i)]; };
  for (int j = 1; j <= p; ++j) {
    left[j] = u - knot(span + 1 - j);
    right[j] = knot(span + j) - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[j][r] = right[r + 1] + left[j - r];
      const double temp = ndu[r][j - 1] / ndu[j][r];
      ndu[r][j] = saved + right[r + 1] * temp;
      saved = left[j - r] * temp;
    }
    ndu[j][j] = saved;
  }
  std::array<std::array<double, kMaxDegree + 1>, 4> ders{};
  for (int j = 0; j <= p; ++j) ders[0][j] = ndu[j][p];
  std::array<std::array<double, kMaxDegree + 1>, 2> a{};
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= derivatives; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[s2][0] = a[s1][0] / ndu[pk + 1][rk];
        d = a[s2][0] * ndu[rk][pk];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = r - 1 <= pk ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][rk + j];
        d += a[s2][j] * ndu[rk + j][pk];
      }
      if (r <= pk) {
        a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
        d += a[s2][k] * ndu[r][pk];
      }
      ders[k][r] = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= derivatives; ++k) {
    for (int j = 0; j <= p; ++j) ders[k][j] *= factor;
    factor *= p - k;
  }
  // Homogeneous derivatives, then the rational quotient rule (A4.2).
  std::array<Vec4, 4> aw{};
  for (int k = 0; k <= 3; ++k) aw[k] = Vec4::Zero();
  for (int k = 0; k <= derivatives; ++k) {
    for (int j = 0; j <= p; ++j)
      aw[k] += ders[k][j] * control[static_cast<std::size_t>(span - p + j)];
  }
  std::array<Vec3, 4> c{};
  const double w = aw[0][3];
  constexpr std::array<std::array<double, 4>, 4> kBinomial{
      {{1, 0, 0, 0}, {1, 1, 0, 0}, {1, 2, 1, 0}, {1, 3, 3, 1}}};
  for (int k = 0; k <= 3; ++k) {
    Vec3 v = aw[k].head<3>();
    for (int i = 1; i <= k; ++i) v -= kBinomial[k][i] * aw[i][3] * c[k - i];
    c[k] = v / w;
  }
  return {c[0], c[1], c[2], c[3]};
}

std::string_view to_string(CatmullRomKind kind) noexcept {
  switch (kind) {
    case CatmullRomKind::kUniform:
      return "uniform";
    case CatmullRomKind::kCentripetal:
      return "centripetal";
    case CatmullRomKind::kChordal:
      return "chordal";
  }
  return "?";
}

core::Result<CatmullRomKind> parse_catmull_rom_kind(std::string_view name) {
  for (const CatmullRomKind k :
       {CatmullRomKind::kUniform, CatmullRomKind::kCentripetal, CatmullRomKind::kChordal}) {
    if (to_string(k) == name) return k;
  }
  return core::parse_error(
      fmt::format("unknown Catmull-Rom kind '{}'; use one of uniform, centripetal, chordal", name));
}

core::Result<Curve> Curve::polyline(std::vector<Vec3> points) {
  if (points.size() < 2) return core::invalid_argument("a polyline needs at least 2 points");
  if (!all_finite(points)) return core::invalid_argument("polyline points must be finite");
  std::vector<Cubic> cubics;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    cubics.push_back({points[i], points[i + 1] - points[i], Vec3::Zero(), Vec3::Zero()});
  }
  return Curve(piecewise(CurveType::kPolyline, std::move(cubics)));
}

core::Result<Curve> Curve::bezier(std::vector<Vec3> control) {
  if (control.size() < 4 || (control.size() - 1) % 3 != 0) {
    return core::invalid_argument(fmt::format(
        "a piecewise cubic Bézier has 3n + 1 control points (n ≥ 1), not {}", control.size()));
  }
  if (!all_finite(control)) return core::invalid_argument("Bézier control points must be finite");
  std::vector<Cubic> cubics;
  for (std::size_t i = 0; i + 3 < control.size(); i += 3) {
    const Vec3 &p0 = control[i], &c1 = control[i + 1], &c2 = control[i + 2], &p1 = control[i + 3];
    cubics.push_back({p0, 3.0 * (c1 - p0), 3.0 * (p0 - 2.0 * c1 + c2), p1 - p0 + 3.0 * (c1 - c2)});
  }
  return Curve(piecewise(CurveType::kBezier, std::move(cubics)));
}

core::Result<Curve> Curve::catmull_rom(std::vector<Vec3> points, CatmullRomKind kind, bool closed) {
  if (points.size() < 2)
    return core::invalid_argument("a Catmull-Rom curve needs at least 2 points");
  if (!all_finite(points)) return core::invalid_argument("Catmull-Rom points must be finite");
  const std::size_t n = points.size();
  for (std::size_t i = 0; i + 1 < n + (closed ? 1 : 0); ++i) {
    if ((points[(i + 1) % n] - points[i]).norm() == 0.0) {
      return core::invalid_argument(fmt::format(
          "points {} and {} coincide; a Catmull-Rom segment needs a direction", i, (i + 1) % n));
    }
  }
  const double alpha = kind == CatmullRomKind::kUniform       ? 0.0
                       : kind == CatmullRomKind::kCentripetal ? 0.5
                                                              : 1.0;
  const auto at = [&](std::ptrdiff_t i) -> Vec3 {
    const auto count = static_cast<std::ptrdiff_t>(n);
    if (closed) return points[static_cast<std::size_t>(((i % count) + count) % count)];
    if (i < 0) return 2.0 * points[0] - points[1];
    if (i >= count) return 2.0 * points[n - 1] - points[n - 2];
    return points[static_cast<std::size_t>(i)];
  };
  std::vector<Cubic> cubics;
  const std::size_t segments = closed ? n : n - 1;
  for (std::size_t s = 0; s < segments; ++s) {
    const auto i = static_cast<std::ptrdiff_t>(s);
    const Vec3 p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    // Barry–Goldman's derivatives at p1 and p2 for knots spaced |ΔP|^α, scaled to the segment.
    const auto spacing = [&](const Vec3& a, const Vec3& b) {
      return std::max(std::pow((b - a).norm(), alpha), 1e-300);
    };
    const double d0 = spacing(p0, p1), d1 = spacing(p1, p2), d2 = spacing(p2, p3);
    const Vec3 m1 = ((p1 - p0) / d0 - (p2 - p0) / (d0 + d1) + (p2 - p1) / d1) * d1;
    const Vec3 m2 = ((p2 - p1) / d1 - (p3 - p1) / (d1 + d2) + (p3 - p2) / d2) * d1;
    cubics.push_back(from_hermite(p1, p2, m1, m2));
  }
  return Curve(piecewise(CurveType::kCatmullRom, std::move(cubics)));
}

core::Result<Curve> Curve::hermite(std::vector<Vec3> points, std::vector<Vec3> tangents) {
  if (points.size() < 2 || points.size() != tangents.size()) {
    return core::invalid_argument(fmt::format(
        "a Hermite curve needs ≥ 2 points and one tangent each ({} points, {} tangents)",
        points.size(), tangents.size()));
  }
  if (!all_finite(points) || !all_finite(tangents))
    return core::invalid_argument("Hermite points and tangents must be finite");
  std::vector<Cubic> cubics;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    cubics.push_back(from_hermite(points[i], points[i + 1], tangents[i], tangents[i + 1]));
  }
  return Curve(piecewise(CurveType::kHermite, std::move(cubics)));
}

core::Result<Curve> Curve::bspline(std::vector<Vec3> control, bool closed) {
  const std::size_t n = control.size();
  if (n < (closed ? 3u : 4u)) {
    return core::invalid_argument(
        fmt::format("a {} cubic B-spline needs at least {} control points, not {}",
                    closed ? "closed" : "open", closed ? 3 : 4, n));
  }
  if (!all_finite(control)) return core::invalid_argument("B-spline control points must be finite");
  std::vector<Cubic> cubics;
  const std::size_t segments = closed ? n : n - 3;
  for (std::size_t s = 0; s < segments; ++s) {
    const Vec3 &c0 = control[s % n], &c1 = control[(s + 1) % n], &c2 = control[(s + 2) % n],
               &c3 = control[(s + 3) % n];
    cubics.push_back({(c0 + 4.0 * c1 + c2) / 6.0, (c2 - c0) / 2.0, (c0 - 2.0 * c1 + c2) / 2.0,
                      (-c0 + 3.0 * c1 - 3.0 * c2 + c3) / 6.0});
  }
  return Curve(piecewise(CurveType::kBSpline, std::move(cubics)));
}

core::Result<Curve> Curve::nurbs(int degree, std::vector<Vec3> control, std::vector<double> weights,
                                 std::vector<double> knots) {
  if (degree < 1 || degree > kMaxDegree)
    return core::invalid_argument(
        fmt::format("NURBS degree {} is outside [1, {}]", degree, kMaxDegree));
  const std::size_t n = control.size();
  if (n < static_cast<std::size_t>(degree) + 1) {
    return core::invalid_argument(fmt::format(
        "a degree-{} NURBS needs at least {} control points, not {}", degree, degree + 1, n));
  }
  if (weights.size() != n)
    return core::invalid_argument(
        fmt::format("{} weights for {} control points", weights.size(), n));
  if (knots.size() != n + static_cast<std::size_t>(degree) + 1) {
    return core::invalid_argument(
        fmt::format("a degree-{} NURBS with {} control points needs {} knots, not {}", degree, n,
                    n + static_cast<std::size_t>(degree) + 1, knots.size()));
  }
  if (!all_finite(control)) return core::invalid_argument("NURBS control points must be finite");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(weights[i] > 0.0) || !std::isfinite(weights[i]))
      return core::invalid_argument(fmt::format("weight {} must be positive", i));
  }
  for (std::size_t i = 0; i < knots.size(); ++i) {
    if (!std::isfinite(knots[i]))
      return core::invalid_argument(fmt::format("knot {} is not finite", i));
    if (i > 0 && knots[i] < knots[i - 1])
      return core::invalid_argument(fmt::format("knot {} decreases", i));
  }
  const auto p = static_cast<std::size_t>(degree);
  const double u0 = knots[p], u1 = knots[n];
  if (!(u1 > u0))
    return core::invalid_argument("the knot domain [knots[degree], knots[count]] is empty");
  auto impl = std::make_shared<Impl>();
  impl->type = CurveType::kNurbs;
  impl->degree = degree;
  for (std::size_t i = 0; i < n; ++i) {
    Vec4 h;
    h << weights[i] * control[i], weights[i];
    impl->control.push_back(h);
  }
  for (std::size_t i = p + 1; i < n; ++i) {
    std::size_t multiplicity = 1;
    while (i + multiplicity < n && knots[i + multiplicity] == knots[i]) ++multiplicity;
    if (multiplicity > p)
      return core::invalid_argument(fmt::format(
          "inner knot {} repeats {} times; at most the degree", knots[i], multiplicity));
    if (knots[i] > u0 && knots[i] < u1 &&
        (impl->breaks.empty() || impl->breaks.back() != knots[i])) {
      impl->breaks.push_back(knots[i]);
    }
  }
  impl->knots = std::move(knots);
  impl->u0 = u0;
  impl->u1 = u1;
  return Curve(std::move(impl));
}

core::Result<Curve> Curve::arc(const Vec3& centre, double radius, const Vec3& x_axis,
                               const Vec3& y_axis, double angle) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    return core::invalid_argument("the arc radius must be positive");
  if (!(angle > 0.0 && angle <= math::kTwoPi + 1e-12))
    return core::invalid_argument("the arc angle must be in (0, 2π]");
  if (!centre.allFinite() || std::abs(x_axis.norm() - 1.0) > 1e-9 ||
      std::abs(y_axis.norm() - 1.0) > 1e-9 || std::abs(x_axis.dot(y_axis)) > 1e-9) {
    return core::invalid_argument(
        "the arc axes must be orthogonal unit vectors and the centre finite");
  }
  // Piegl & Tiller A7.1: ≤ 90° pieces, each a quadratic with middle weight cos(Δθ/2).
  const int pieces = std::max(1, static_cast<int>(std::ceil(angle / math::kHalfPi - 1e-12)));
  const double step = angle / pieces;
  const double w = std::cos(step / 2.0);
  std::vector<Vec3> control{centre + radius * x_axis};
  std::vector<double> weights{1.0};
  std::vector<double> knots{0.0, 0.0, 0.0};
  for (int k = 0; k < pieces; ++k) {
    const double mid = (k + 0.5) * step, end = (k + 1) * step;
    control.push_back(centre + (radius / w) * (std::cos(mid) * x_axis + std::sin(mid) * y_axis));
    control.push_back(centre + radius * (std::cos(end) * x_axis + std::sin(end) * y_axis));
    weights.push_back(w);
    weights.push_back(1.0);
    if (k + 1 < pieces)
      knots.insert(knots.end(), {static_cast<double>(k + 1), static_cast<double>(k + 1)});
  }
  knots.insert(knots.end(), 3, static_cast<double>(pieces));
  return nurbs(2, std::move(control), std::move(weights), std::move(knots));
}

core::Result<Curve> Curve::helix(const Vec3& centre, double radius, const Vec3& x_axis,
                                 const Vec3& y_axis, double pitch, double angle) {
  if (!(radius > 0.0) || !std::isfinite(radius))
    return core::invalid_argument("the helix radius must be positive");
  if (!(angle > 0.0) || !std::isfinite(angle))
    return core::invalid_argument("the helix angle must be positive (radians turned)");
  if (!std::isfinite(pitch)) return core::invalid_argument("the helix pitch must be finite");
  if (!centre.allFinite() || std::abs(x_axis.norm() - 1.0) > 1e-9 ||
      std::abs(y_axis.norm() - 1.0) > 1e-9 || std::abs(x_axis.dot(y_axis)) > 1e-9) {
    return core::invalid_argument(
        "the helix axes must be orthogonal unit vectors and the centre finite");
  }
  auto impl = std::make_shared<Impl>();
  impl->type = CurveType::kHelix;
  impl->u0 = 0.0;
  impl->u1 = angle;
  impl->centre = centre;
  impl->radius = radius;
  impl->x_axis = x_axis;
  impl->y_axis = y_axis;
  impl->z_axis = x_axis.cross(y_axis);
  impl->rise = pitch / math::kTwoPi;
  return Curve(std::move(impl));
}

CurveType Curve::type() const noexcept { return impl_->type; }
double Curve::u_min() const noexcept { return impl_->u0; }
double Curve::u_max() const noexcept { return impl_->u1; }
std::span<const double> Curve::breaks() const noexcept { return impl_->breaks; }

CurvePoint Curve::evaluate(double u) const noexcept {
  switch (impl_->type) {
    case CurveType::kNurbs:
      return impl_->evaluate_nurbs(u);
    case CurveType::kHelix:
      return impl_->evaluate_helix(u);
    default:
      return impl_->evaluate_piecewise(u);
  }
}

}  // namespace kinema::path
