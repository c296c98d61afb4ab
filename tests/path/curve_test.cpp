// Space curves: closed forms, independent algorithms (de Casteljau, Barry–Goldman, Cox–de Boor),
// and finite differences of every derivative.
#include "kinema/path/curve.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "kinema_test/matchers.hpp"

#include "kinema/math/random_rotation.hpp"

namespace kinema::path {
namespace {

using math::Vec3;

std::vector<Vec3> random_points(std::size_t n, std::uint64_t seed) {
  math::SplitMix64 rng(seed);
  std::vector<Vec3> p;
  for (std::size_t i = 0; i < n; ++i)
    p.emplace_back(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));
  return p;
}

// Central differences of position, d1 and d2 against d1, d2 and d3, away from the breaks.
void expect_derivatives_match(const Curve& c, const char* what) {
  const double h = 1e-5;
  math::SplitMix64 rng(99);
  for (int i = 0; i < 200; ++i) {
    const double u = rng.uniform(c.u_min() + 2 * h, c.u_max() - 2 * h);
    bool near_break = false;
    for (double b : c.breaks()) near_break = near_break || std::abs(u - b) < 3 * h;
    if (near_break) continue;
    const CurvePoint p = c.evaluate(u), a = c.evaluate(u - h), b = c.evaluate(u + h);
    const double scale = 1.0 + p.d1.norm() + p.d2.norm() + p.d3.norm();
    EXPECT_VECTOR_NEAR((b.position - a.position) / (2 * h), p.d1, 1e-7 * scale)
        << what << " u = " << u;
    EXPECT_VECTOR_NEAR((b.d1 - a.d1) / (2 * h), p.d2, 1e-7 * scale) << what << " u = " << u;
    EXPECT_VECTOR_NEAR((b.d2 - a.d2) / (2 * h), p.d3, 1e-6 * scale) << what << " u = " << u;
  }
}

TEST(Curve, EveryKindHasConsistentDerivatives) {
  const auto pts = random_points(7, 1);
  expect_derivatives_match(Curve::polyline(pts).value(), "polyline");
  expect_derivatives_match(Curve::bezier(pts).value(), "bezier");
  for (auto kind :
       {CatmullRomKind::kUniform, CatmullRomKind::kCentripetal, CatmullRomKind::kChordal}) {
    expect_derivatives_match(Curve::catmull_rom(pts, kind).value(), "catmull-rom");
    expect_derivatives_match(Curve::catmull_rom(pts, kind, true).value(), "closed catmull-rom");
  }
  expect_derivatives_match(Curve::hermite(pts, random_points(7, 2)).value(), "hermite");
  expect_derivatives_match(Curve::bspline(pts).value(), "bspline");
  expect_derivatives_match(Curve::bspline(pts, true).value(), "closed bspline");
  const std::vector<double> w{1.0, 0.5, 2.0, 1.0, 0.7, 1.3, 1.0};
  expect_derivatives_match(Curve::nurbs(3, pts, w, {0, 0, 0, 0, 0.3, 1.1, 1.5, 2, 2, 2, 2}).value(),
                           "nurbs");
  expect_derivatives_match(Curve::nurbs(4, pts, w, {0, 0, 0, 0, 0, 1, 2.5, 3, 3, 3, 3, 3}).value(),
                           "quartic nurbs");
}

Vec3 de_casteljau(Vec3 a, Vec3 b, Vec3 c, Vec3 d, double t) {
  const auto lerp = [t](const Vec3& p, const Vec3& q) { return Vec3(p + t * (q - p)); };
  const Vec3 ab = lerp(a, b), bc = lerp(b, c), cd = lerp(c, d);
  return lerp(lerp(ab, bc), lerp(bc, cd));
}

TEST(Curve, BezierMatchesDeCasteljau) {
  const auto p = random_points(10, 3);
  const Curve c = Curve::bezier(p).value();
  EXPECT_DOUBLE_EQ(c.u_max(), 3.0);
  for (int s = 0; s < 3; ++s) {
    for (double t : {0.0, 0.2, 0.5, 0.9}) {
      EXPECT_VECTOR_NEAR(c.position(s + t),
                         de_casteljau(p[3 * s], p[3 * s + 1], p[3 * s + 2], p[3 * s + 3], t),
                         1e-14);
    }
  }
  EXPECT_VECTOR_NEAR(c.position(3.0), p[9], 1e-14);
}

TEST(Curve, CatmullRomMatchesBarryGoldman) {
  const std::vector<Vec3> p{{0, 0, 0}, {1, 0.1, 0}, {1.1, 0, 0.2}, {3, 2, 0}, {3.2, 2.5, 1}};
  for (auto [kind, alpha] :
       {std::pair{CatmullRomKind::kUniform, 0.0}, std::pair{CatmullRomKind::kCentripetal, 0.5},
        std::pair{CatmullRomKind::kChordal, 1.0}}) {
    const Curve c = Curve::catmull_rom(p, kind).value();
    for (std::size_t s = 1; s + 2 < p.size(); ++s) {
      double t0 = 0, t1 = std::pow((p[s] - p[s - 1]).norm(), alpha);
      double t2 = t1 + std::pow((p[s + 1] - p[s]).norm(), alpha),
             t3 = t2 + std::pow((p[s + 2] - p[s + 1]).norm(), alpha);
      for (double u : {0.0, 0.3, 0.5, 0.8}) {
        const double tau = t1 + u * (t2 - t1);
        const auto lerp = [tau](const Vec3& a, const Vec3& b, double ta, double tb) {
          return Vec3(a * ((tb - tau) / (tb - ta)) + b * ((tau - ta) / (tb - ta)));
        };
        const Vec3 a1 = lerp(p[s - 1], p[s], t0, t1), a2 = lerp(p[s], p[s + 1], t1, t2),
                   a3 = lerp(p[s + 1], p[s + 2], t2, t3);
        const Vec3 expected = lerp(lerp(a1, a2, t0, t2), lerp(a2, a3, t1, t3), t1, t2);
        EXPECT_VECTOR_NEAR(c.position(static_cast<double>(s) + u), expected, 1e-13);
      }
    }
  }
  EXPECT_FALSE(Curve::catmull_rom({{0, 0, 0}, {0, 0, 0}, {1, 0, 0}}, CatmullRomKind::kCentripetal));
}

// Cox–de Boor recursion, the textbook definition (independent of A2.3).
double basis(int i, int p, double u, const std::vector<double>& k) {
  if (p == 0) return (k[i] <= u && u < k[i + 1]) ? 1.0 : 0.0;
  double left = 0.0, right = 0.0;
  if (k[i + p] > k[i]) left = (u - k[i]) / (k[i + p] - k[i]) * basis(i, p - 1, u, k);
  if (k[i + p + 1] > k[i + 1])
    right = (k[i + p + 1] - u) / (k[i + p + 1] - k[i + 1]) * basis(i + 1, p - 1, u, k);
  return left + right;
}

TEST(Curve, NurbsMatchesCoxDeBoorAndUniformBSplines) {
  const auto p = random_points(6, 4);
  const std::vector<double> w{1.0, 0.4, 2.0, 1.5, 0.8, 1.0};
  const std::vector<double> knots{0, 0, 0, 0, 0.7, 1.6, 3, 3, 3, 3};
  const Curve c = Curve::nurbs(3, p, w, knots).value();
  for (double u = 0.0; u < 3.0; u += 0.137) {
    Vec3 num = Vec3::Zero();
    double den = 0.0;
    for (int i = 0; i < 6; ++i) {
      const double b = basis(i, 3, u, knots) * w[static_cast<std::size_t>(i)];
      num += b * p[static_cast<std::size_t>(i)];
      den += b;
    }
    EXPECT_VECTOR_NEAR(c.position(u), num / den, 1e-13) << u;
  }
  EXPECT_VECTOR_NEAR(c.position(3.0), p.back(), 1e-14);  // clamped end
  // A uniform cubic B-spline is the NURBS with unit weights on uniform knots.
  const Curve uniform = Curve::bspline(p).value();
  const Curve as_nurbs =
      Curve::nurbs(3, p, std::vector<double>(6, 1.0), {-3, -2, -1, 0, 1, 2, 3, 4, 5, 6}).value();
  for (double u = 0.0; u <= 3.0; u += 0.25) {
    const CurvePoint a = uniform.evaluate(u), b = as_nurbs.evaluate(u);
    EXPECT_VECTOR_NEAR(a.position, b.position, 1e-13);
    EXPECT_VECTOR_NEAR(a.d1, b.d1, 1e-12);
    EXPECT_VECTOR_NEAR(a.d2, b.d2, 1e-12);
    EXPECT_VECTOR_NEAR(a.d3, b.d3, 1e-11);
  }
}

TEST(Curve, NurbsArcsAreExactCircles) {
  const Vec3 centre(1, 2, 3);
  for (double angle : {0.3, math::kHalfPi, 2.0, math::kPi, 5.0, math::kTwoPi}) {
    const Curve c = Curve::arc(centre, 2.5, Vec3::UnitX(), Vec3::UnitY(), angle).value();
    for (double u = c.u_min(); u <= c.u_max(); u += 0.01) {
      EXPECT_NEAR((c.position(u) - centre).norm(), 2.5, 1e-14);
      EXPECT_NEAR(c.position(u).z(), 3.0, 1e-14);
    }
    EXPECT_VECTOR_NEAR(c.position(c.u_max()),
                       Vec3(centre + 2.5 * Vec3(std::cos(angle), std::sin(angle), 0)), 1e-14);
  }
  EXPECT_FALSE(Curve::arc(centre, -1, Vec3::UnitX(), Vec3::UnitY(), 1.0));
  EXPECT_FALSE(Curve::arc(centre, 1, Vec3::UnitX(), Vec3::UnitX(), 1.0));
}

TEST(Curve, BadInputSaysWhy) {
  EXPECT_FALSE(Curve::polyline({{0, 0, 0}}));
  EXPECT_FALSE(Curve::bezier(random_points(5, 1)));
  EXPECT_FALSE(Curve::hermite(random_points(3, 1), random_points(2, 1)));
  EXPECT_FALSE(Curve::bspline(random_points(3, 1)));
  EXPECT_TRUE(Curve::bspline(random_points(3, 1), true));
  const auto p = random_points(4, 1);
  EXPECT_FALSE(Curve::nurbs(3, p, {1, 1, 1, 1}, {0, 0, 0, 0, 1, 1, 1}));      // knot count
  EXPECT_FALSE(Curve::nurbs(3, p, {1, -1, 1, 1}, {0, 0, 0, 0, 1, 1, 1, 1}));  // weight
  EXPECT_FALSE(Curve::nurbs(3, p, {1, 1, 1, 1}, {0, 0, 0, 1, 0, 1, 1, 1}));   // decreasing
  EXPECT_FALSE(Curve::nurbs(9, p, {1, 1, 1, 1}, {0, 0, 0, 0, 1, 1, 1, 1}));   // degree
  EXPECT_FALSE(Curve::polyline({{0, 0, 0}, {NAN, 0, 0}}));
}

}  // namespace
}  // namespace kinema::path
