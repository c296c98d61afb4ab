// The cubic Hermite family of keys (Catmull-Rom, centripetal, cardinal, Kochanek–Bartels,
// explicit Hermite), against closed forms, finite differences and Barry–Goldman's pyramid.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kinema/curve/fcurve.hpp"
#include "kinema/curve/track.hpp"

namespace kinema::curve {
namespace {

FCurve curve(const std::vector<double>& times, const std::vector<double>& values, Interpolation ipo,
             double tension = 0.0, double continuity = 0.0, double bias = 0.0) {
  FCurveDesc d;
  for (std::size_t i = 0; i < times.size(); ++i) {
    Key k;
    k.time = times[i];
    k.value = values[i];
    k.interpolation = ipo;
    k.tension = tension;
    k.continuity = continuity;
    k.bias = bias;
    d.keys.push_back(k);
  }
  return FCurve::build(d).value();
}

double slope(const FCurve& c, double t, double h) {
  return (c.evaluate(t + h) - c.evaluate(t)) / h;
}

TEST(Hermite, UniformCatmullRomIsTheTextbookMatrix) {
  const std::vector<double> p{0.3, -1.2, 2.5, 0.7, 1.9};
  const FCurve c = curve({0, 1, 2, 3, 4}, p, Interpolation::kCatmullRom);
  for (std::size_t s = 1; s + 2 < p.size(); ++s) {
    for (double u : {0.1, 0.37, 0.5, 0.81}) {
      const double p0 = p[s - 1], p1 = p[s], p2 = p[s + 1], p3 = p[s + 2];
      const double expected =
          0.5 * (2 * p1 + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                 (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u);
      EXPECT_NEAR(c.evaluate(static_cast<double>(s) + u), expected, 1e-13) << s << " " << u;
    }
  }
}

TEST(Hermite, CatmullRomReproducesLinearDataAtAnySpacing) {
  const std::vector<double> t{0, 0.3, 1.4, 1.5, 3.0};
  std::vector<double> v;
  for (double x : t) v.push_back(2.0 * x - 1.0);
  for (Interpolation ipo : {Interpolation::kCatmullRom, Interpolation::kKochanekBartels}) {
    const FCurve c = curve(t, v, ipo);
    for (int i = 0; i <= 300; ++i) EXPECT_NEAR(c.evaluate(i * 0.01), 2.0 * i * 0.01 - 1.0, 1e-12);
  }
}

TEST(Hermite, CardinalWithFullTensionHasFlatKeys) {
  // Tension 1 zeroes the tangents: each segment is the smoothstep between its keys.
  const FCurve c = curve({0, 1, 3}, {0, 2, -1}, Interpolation::kCardinal, 1.0);
  for (double u : {0.2, 0.5, 0.9}) {
    EXPECT_NEAR(c.evaluate(u), 2.0 * (3 * u * u - 2 * u * u * u), 1e-13);
    EXPECT_NEAR(c.evaluate(1 + 2 * u), 2.0 - 3.0 * (3 * u * u - 2 * u * u * u), 1e-13);
  }
  // Half tension halves the Catmull-Rom tangent at the interior key.
  const FCurve half = curve({0, 1, 2}, {0, 1, 4}, Interpolation::kCardinal, 0.5);
  EXPECT_NEAR(slope(half, 1.0, 1e-7), 0.5 * (4.0 - 0.0) / 2.0, 1e-5);
}

TEST(Hermite, KochanekBartelsTangentsMatchTheirFormula) {
  const double tension = 0.2, continuity = -0.4, bias = 0.3;
  const std::vector<double> t{0, 1, 2.5}, v{0, 1, 0.5};
  const FCurve c = curve(t, v, Interpolation::kKochanekBartels, tension, continuity, bias);
  const double d0 = v[1] - v[0], d1 = v[2] - v[1], span = t[2] - t[0];
  const double out = (1 - tension) *
                     ((1 + bias) * (1 + continuity) * d0 + (1 - bias) * (1 - continuity) * d1) /
                     span;
  const double in = (1 - tension) *
                    ((1 + bias) * (1 - continuity) * d0 + (1 - bias) * (1 + continuity) * d1) /
                    span;
  EXPECT_NEAR(slope(c, 1.0, 1e-7), out, 1e-5);
  EXPECT_NEAR(slope(c, 1.0, -1e-7), in, 1e-5);
  EXPECT_GT(std::abs(out - in), 0.1);  // continuity ≠ 0: a corner at the key
  // All three zero: Catmull-Rom.
  const FCurve kb = curve(t, v, Interpolation::kKochanekBartels);
  const FCurve cr = curve(t, v, Interpolation::kCatmullRom);
  for (double x = 0.05; x < 2.5; x += 0.1) EXPECT_NEAR(kb.evaluate(x), cr.evaluate(x), 1e-14);
}

TEST(Hermite, ExplicitTangentsAreTheSlopesAtTheKeys) {
  FCurveDesc d;
  for (auto [t, v, in, out] : {std::tuple{0.0, 1.0, 0.0, 3.0}, std::tuple{2.0, 0.0, -1.0, 4.0},
                               std::tuple{3.0, 2.0, 0.5, 0.0}}) {
    Key k;
    k.time = t, k.value = v, k.interpolation = Interpolation::kHermite, k.tangent_in = in,
    k.tangent_out = out;
    d.keys.push_back(k);
  }
  const FCurve c = FCurve::build(d).value();
  EXPECT_NEAR(slope(c, 0.0, 1e-7), 3.0, 1e-5);
  EXPECT_NEAR(slope(c, 2.0, -1e-7), -1.0, 1e-5);
  EXPECT_NEAR(slope(c, 2.0, 1e-7), 4.0, 1e-5);
  EXPECT_NEAR(slope(c, 3.0, -1e-7), 0.5, 1e-5);
  // The equivalent Bézier handles are a third of the segment along the tangent.
  EXPECT_NEAR(c.keys()[1].right_handle.x(), 2.0 + 1.0 / 3.0, 1e-15);
  EXPECT_NEAR(c.keys()[1].right_handle.y(), 4.0 / 3.0, 1e-15);
}

// Barry–Goldman's pyramidal evaluation of the Catmull-Rom curve with knots t0…t3 at parameter τ
// in [t1, t2]: an independent algorithm for centripetal Catmull-Rom.
template <class P>
P barry_goldman(const P& p0, const P& p1, const P& p2, const P& p3, double t0, double t1, double t2,
                double t3, double tau) {
  const auto lerp = [&](const P& a, const P& b, double ta, double tb) {
    return P(a * ((tb - tau) / (tb - ta)) + b * ((tau - ta) / (tb - ta)));
  };
  const P a1 = lerp(p0, p1, t0, t1), a2 = lerp(p1, p2, t1, t2), a3 = lerp(p2, p3, t2, t3);
  const P b1 = lerp(a1, a2, t0, t2), b2 = lerp(a2, a3, t1, t3);
  return lerp(b1, b2, t1, t2);
}

TEST(Hermite, CentripetalMatchesBarryGoldmanOnAVectorTrack) {
  // A 2D path with very uneven chords (where uniform Catmull-Rom forms a loop); key times evenly
  // spaced: the track runs through the centripetal curve, each segment linearly in time.
  const std::vector<math::Vec2> p{{0, 0}, {1, 0.1}, {1.1, 0.0}, {3, 2}, {3.2, 2.5}};
  TrackDesc d;
  d.type = TrackType::kVec2;
  for (std::size_t i = 0; i < p.size(); ++i) {
    TrackKey k;
    k.time = static_cast<double>(i);
    k.value = {p[i].x(), p[i].y()};
    k.interpolation = Interpolation::kCentripetal;
    d.keys.push_back(k);
  }
  const Track track = Track::build(d).value();
  std::vector<double> knot{0.0};
  for (std::size_t i = 1; i < p.size(); ++i)
    knot.push_back(knot.back() + std::sqrt((p[i] - p[i - 1]).norm()));
  for (std::size_t s = 1; s + 2 < p.size(); ++s) {
    for (double u : {0.0, 0.15, 0.5, 0.77, 0.99}) {
      const double tau = knot[s] + u * (knot[s + 1] - knot[s]);
      const math::Vec2 expected = barry_goldman(p[s - 1], p[s], p[s + 1], p[s + 2], knot[s - 1],
                                                knot[s], knot[s + 1], knot[s + 2], tau);
      double out[2];
      track.evaluate(static_cast<double>(s) + u, out);
      EXPECT_NEAR(out[0], expected.x(), 1e-12);
      EXPECT_NEAR(out[1], expected.y(), 1e-12);
    }
  }
}

TEST(Hermite, RepeatedValuesDoNotBreakCentripetal) {
  const FCurve c = curve({0, 1, 2, 3}, {1, 1, 1, 2}, Interpolation::kCentripetal);
  for (double t = 0; t <= 3; t += 0.01) EXPECT_TRUE(std::isfinite(c.evaluate(t)));
  EXPECT_NEAR(c.evaluate(0.5), 1.0, 1e-15);
}

TEST(Hermite, RotationInterpolationsAreRejectedOnScalars) {
  FCurveDesc d;
  Key k;
  k.interpolation = Interpolation::kSquad;
  d.keys = {k};
  const auto c = FCurve::build(d);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message.find("squad"), std::string::npos);
}

TEST(Hermite, NamesRoundTrip) {
  for (Interpolation i : {Interpolation::kCatmullRom, Interpolation::kCentripetal,
                          Interpolation::kCardinal, Interpolation::kKochanekBartels,
                          Interpolation::kHermite, Interpolation::kSquad, Interpolation::kSpline}) {
    EXPECT_EQ(parse_interpolation(to_string(i)).value(), i);
  }
}

}  // namespace
}  // namespace kinema::curve
