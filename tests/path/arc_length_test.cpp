// Arc length and its inverse against closed forms, and speed profiles.
#include "kinema/path/arc_length.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema/path/speed.hpp"

namespace kinema::path {
namespace {

using math::Vec3;

TEST(ArcLength, ClosedForms) {
  // A straight polyline: exact.
  const Curve line = Curve::polyline({{0, 0, 0}, {3, 4, 0}, {3, 4, 12}}).value();
  const ArcLength a = ArcLength::build(line).value();
  EXPECT_NEAR(a.total(), 17.0, 1e-13);
  EXPECT_NEAR(a.length_at(1.5), 5.0 + 6.0, 1e-13);
  // A circle (exact NURBS): 2πr.
  const Curve circle =
      Curve::arc(Vec3::Zero(), 1.5, Vec3::UnitY(), Vec3::UnitZ(), math::kTwoPi).value();
  EXPECT_NEAR(ArcLength::build(circle).value().total() / (math::kTwoPi * 1.5) - 1.0, 0.0, 1e-12);
  // The parabola (t, t², 0), t ∈ [0, 2], as a cubic Bézier: ∫√(1 + 4t²) dt.
  const Curve parabola =
      Curve::bezier({{0, 0, 0}, {2.0 / 3, 0, 0}, {4.0 / 3, 4.0 / 3, 0}, {2, 4, 0}}).value();
  const auto exact = [](double t) {
    return 0.5 * t * std::sqrt(1 + 4 * t * t) + 0.25 * std::asinh(2 * t);
  };
  const ArcLength p = ArcLength::build(parabola).value();
  EXPECT_NEAR(p.total() / exact(2.0) - 1.0, 0.0, 1e-12);
  for (double u : {0.1, 0.37, 0.5, 0.9})
    EXPECT_NEAR(p.length_at(u) / exact(2 * u) - 1.0, 0.0, 1e-11);
}

TEST(ArcLength, InversionRoundTripsAndSamplesAtConstantSpeed) {
  const Curve c = Curve::catmull_rom({{0, 0, 0}, {1, 2, 0}, {3, 2, 1}, {4, 0, 1}, {6, 1, -2}},
                                     CatmullRomKind::kCentripetal)
                      .value();
  const ArcLength a = ArcLength::build(c).value();
  for (double u = 0.0; u <= 4.0; u += 0.0371) EXPECT_NEAR(a.parameter_at(a.length_at(u)), u, 1e-9);
  const auto u = a.uniform_parameters(101);
  ASSERT_EQ(u.size(), 101u);
  EXPECT_EQ(u.front(), c.u_min());
  EXPECT_EQ(u.back(), c.u_max());
  for (std::size_t i = 0; i < u.size(); ++i) {
    EXPECT_NEAR(a.length_at(u[i]) / a.total(), static_cast<double>(i) / 100.0, 1e-9);
  }
  EXPECT_EQ(a.parameter_at(-1.0), c.u_min());
  EXPECT_EQ(a.parameter_at(1e9), c.u_max());
  EXPECT_FALSE(ArcLength::build(c, {.tolerance = 0.0}));
}

TEST(ArcLength, StationaryStretchesDoNotBreakInversion) {
  // A Bézier with coincident control points: zero speed at the ends.
  const Curve c = Curve::bezier({{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}}).value();
  const ArcLength a = ArcLength::build(c).value();
  EXPECT_NEAR(a.total(), 1.0, 1e-12);
  for (double s : {0.0, 1e-6, 0.25, 0.5, 0.999999, 1.0})
    EXPECT_NEAR(a.length_at(a.parameter_at(s)), s, 1e-11);
}

TEST(Speed, ProfilesStartAtRestAndArrive) {
  const double L = 10.0;
  EXPECT_NEAR(distance_at(SineEaseInOut{.duration = 4.0}, 2.0, L), 5.0, 1e-14);
  EXPECT_NEAR(distance_at(SineEaseInOut{.duration = 4.0}, 1.0, L),
              L * (1 - std::cos(math::kPi / 4)) / 2, 1e-14);
  const ConstantAccelerationRamps ramps{.duration = 4.0, .accelerate = 1.0, .decelerate = 2.0};
  ASSERT_TRUE(validate(ramps));
  const double v = L / (4.0 - 1.5);  // cruise speed
  EXPECT_NEAR(distance_at(ramps, 1.0, L), 0.5 * v * 1.0, 1e-12);
  EXPECT_NEAR(distance_at(ramps, 2.0, L), 0.5 * v + v, 1e-12);
  EXPECT_NEAR(distance_at(ramps, 4.0, L), L, 1e-12);
  // Speed is continuous (finite differences across the ramp joins) and zero at the ends.
  for (double t : {1.0, 2.0}) {
    const double h = 1e-6;
    const double before = (distance_at(ramps, t, L) - distance_at(ramps, t - h, L)) / h;
    const double after = (distance_at(ramps, t + h, L) - distance_at(ramps, t, L)) / h;
    EXPECT_NEAR(before, after, 1e-4);
  }
  EXPECT_NEAR((distance_at(ramps, 4.0, L) - distance_at(ramps, 4.0 - 1e-6, L)) / 1e-6, 0.0, 1e-4);
  EXPECT_FALSE(
      validate(ConstantAccelerationRamps{.duration = 1.0, .accelerate = 0.8, .decelerate = 0.8}));
  EXPECT_FALSE(validate(ConstantSpeed{.duration = 0.0}));
  // A keyed distance (fraction of the path), e.g. from a clip.
  curve::TrackDesc d;
  d.keys.resize(2);
  d.keys[0].time = 0, d.keys[0].value = {0.0};
  d.keys[1].time = 2, d.keys[1].value = {1.0};
  const KeyedDistance keyed{curve::Track::build(d).value(), true};
  ASSERT_TRUE(validate(keyed));
  EXPECT_NEAR(distance_at(keyed, 1.0, L), 5.0, 1e-12);  // auto-clamped Bézier ease: the midpoint
  EXPECT_NEAR(distance_at(keyed, 3.0, L), L, 1e-15);
}

}  // namespace
}  // namespace kinema::path
