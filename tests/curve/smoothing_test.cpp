// Continuous-acceleration auto-handle smoothing (AutoSmoothing::kContinuousAcceleration) against
// closed forms: an all-auto run is a C² cubic spline through its keys, so it must equal the
// natural, end-slope and periodic cubic splines computed here independently (second-derivative
// formulation, dense Eigen solve); finite differences check the continuity of the second
// derivative and the zero acceleration at vector handles; auto-clamped curves stay inside each
// segment's key values; runs end where Blender ends them. Blender itself is the oracle of
// curve.blender_oracle (tests/oracle/blender_fcurve.py).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "kinema/curve/fcurve.hpp"
#include "kinema/curve/track.hpp"
#include "kinema/math/random_rotation.hpp"

namespace kinema::curve {
namespace {

struct Points {
  std::vector<double> t, y;
};

Points random_points(math::SplitMix64& rng, int n) {
  Points p;
  double t = rng.uniform(-3.0, 3.0);
  for (int i = 0; i < n; ++i) {
    p.t.push_back(t);
    p.y.push_back(rng.uniform(-5.0, 5.0));
    t += rng.uniform(0.2, 4.0);  // uneven spacing: interval ratios up to 20
  }
  return p;
}

FCurve build(const Points& p, HandleType type, Extrapolation extrapolation,
             AutoSmoothing smoothing = AutoSmoothing::kContinuousAcceleration) {
  FCurveDesc d;
  d.extrapolation = extrapolation;
  d.auto_smoothing = smoothing;
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    Key k;
    k.time = p.t[i];
    k.value = p.y[i];
    k.left_type = k.right_type = type;
    d.keys.push_back(k);
  }
  return FCurve::build(d).value();
}

enum class End { kNatural, kFlat, kPeriodic };

// The cubic spline through the points by its second derivatives M at the keys (the textbook
// formulation, independent of Bézier handles): natural (M = 0 at the ends), flat (slope 0 at the
// ends) or periodic (the last point is the first one a period later; values need not repeat, the
// slopes and second derivatives do).
class Spline {
 public:
  Spline(Points p, End end) : p_(std::move(p)) {
    const int n = static_cast<int>(p_.t.size());
    const auto h = [&](int i) { return p_.t[i + 1] - p_.t[i]; };
    const auto slope = [&](int i) { return (p_.y[i + 1] - p_.y[i]) / h(i); };
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
    for (int i = 1; i + 1 < n; ++i) {
      a(i, i - 1) = h(i - 1);
      a(i, i) = 2.0 * (h(i - 1) + h(i));
      a(i, i + 1) = h(i);
      b(i) = 6.0 * (slope(i) - slope(i - 1));
    }
    if (end == End::kNatural) {
      a(0, 0) = a(n - 1, n - 1) = 1.0;
    } else if (end == End::kFlat) {
      a(0, 0) = 2.0 * h(0), a(0, 1) = h(0), b(0) = 6.0 * slope(0);
      a(n - 1, n - 2) = h(n - 2), a(n - 1, n - 1) = 2.0 * h(n - 2), b(n - 1) = -6.0 * slope(n - 2);
    } else {
      // Key 0 ≡ key n−1: equal second derivatives, and the slope equation across the seam.
      a(0, 0) = 2.0 * (h(n - 2) + h(0));
      a(0, 1) += h(0);
      a(0, n - 2) += h(n - 2);  // the same unknown as a(0, 1) when n = 3
      b(0) = 6.0 * (slope(0) - slope(n - 2));
      a(n - 1, 0) = 1.0, a(n - 1, n - 1) = -1.0;
    }
    m_ = a.fullPivLu().solve(b);
  }

  [[nodiscard]] double operator()(double t) const {
    std::size_t i = 0;
    while (i + 2 < p_.t.size() && t > p_.t[i + 1]) ++i;
    const double h = p_.t[i + 1] - p_.t[i];
    const double a = p_.t[i + 1] - t, b = t - p_.t[i];
    return m_(i) * a * a * a / (6 * h) + m_(i + 1) * b * b * b / (6 * h) +
           (p_.y[i] / h - m_(i) * h / 6) * a + (p_.y[i + 1] / h - m_(i + 1) * h / 6) * b;
  }

 private:
  Points p_;
  Eigen::VectorXd m_;
};

// One-sided derivatives at t from four samples a step e apart on one side (side = −1 before,
// +1 after): exact for a cubic, so on a piecewise cubic curve only rounding remains when the
// samples stay in one segment.
double slope(const FCurve& c, double t, double e, double side) {
  const auto f = [&](int k) { return c.evaluate(t + side * k * e); };
  return side * (-11 * f(0) + 18 * f(1) - 9 * f(2) + 2 * f(3)) / (6 * e);
}
double acceleration(const FCurve& c, double t, double e, double side) {
  const auto f = [&](int k) { return c.evaluate(t + side * k * e); };
  return (2 * f(0) - 5 * f(1) + 4 * f(2) - f(3)) / (e * e);
}

// The largest difference between the curve and the spline over the key range, relative to the
// largest key value.
double distance(const FCurve& curve, const Spline& spline, const Points& p) {
  double worst = 0.0;
  const double t0 = p.t.front(), t1 = p.t.back();
  for (int i = 0; i <= 4000; ++i) {
    const double t = t0 + (t1 - t0) * i / 4000.0;
    worst = std::max(worst, std::abs(curve.evaluate(t) - spline(t)));
  }
  return worst / 5.0;
}

TEST(AutoSmoothing, AutoKeysWithLinearExtrapolationMakeTheNaturalSpline) {
  math::SplitMix64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const Points p = random_points(rng, 3 + trial % 12);
    const FCurve curve = build(p, HandleType::kAuto, Extrapolation::kLinear);
    EXPECT_LE(distance(curve, Spline(p, End::kNatural), p), 1e-10) << "trial " << trial;
  }
  // The test can fail: without smoothing the same curves are not the natural spline.
  const Points p = random_points(rng, 8);
  EXPECT_GT(distance(build(p, HandleType::kAuto, Extrapolation::kLinear, AutoSmoothing::kNone),
                     Spline(p, End::kNatural), p),
            1e-3);
}

TEST(AutoSmoothing, HeldEndsMakeTheSplineWithFlatEnds) {
  // Constant extrapolation holds the auto end keys flat (Blender's automatic ease): the run's
  // ends are fixed with slope 0.
  math::SplitMix64 rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    const Points p = random_points(rng, 3 + trial % 12);
    const FCurve curve = build(p, HandleType::kAuto, Extrapolation::kConstant);
    EXPECT_LE(distance(curve, Spline(p, End::kFlat), p), 1e-10) << "trial " << trial;
  }
}

TEST(AutoSmoothing, RepeatingAutoCurveIsThePeriodicSpline) {
  math::SplitMix64 rng(9);
  for (int trial = 0; trial < 50; ++trial) {
    Points p = random_points(rng, 3 + trial % 12);
    const bool offset = trial % 2 == 1;
    if (!offset) p.y.back() = p.y.front();
    const FCurve curve =
        build(p, HandleType::kAuto, offset ? Extrapolation::kCyclicOffset : Extrapolation::kCyclic);
    EXPECT_LE(distance(curve, Spline(p, End::kPeriodic), p), 1e-10) << "trial " << trial;
    // Through the seam: slope and second derivative continue (one-sided differences).
    const double e = 1e-2 * std::min(p.t[1] - p.t[0], p.t.back() - p.t[p.t.size() - 2]);
    const double t = p.t.front();
    const double s0 = slope(curve, t, e, -1), s1 = slope(curve, t, e, 1);
    const double a0 = acceleration(curve, t, e, -1), a1 = acceleration(curve, t, e, 1);
    EXPECT_NEAR(s0, s1, 1e-7 * (1.0 + std::abs(s1))) << "trial " << trial;
    EXPECT_NEAR(a0, a1, 1e-6 * (1.0 + std::abs(a1))) << "trial " << trial;
  }
}

// One-sided second derivatives on both sides of every interior key: equal with smoothing, not
// in Blender's older mode.
TEST(AutoSmoothing, SecondDerivativeIsContinuousAtInteriorKeys) {
  math::SplitMix64 rng(10);
  double worst_smoothed = 0.0, worst_plain = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    const Points p = random_points(rng, 4 + trial % 8);
    for (const AutoSmoothing mode :
         {AutoSmoothing::kContinuousAcceleration, AutoSmoothing::kNone}) {
      const FCurve curve = build(p, HandleType::kAuto, Extrapolation::kLinear, mode);
      for (std::size_t i = 1; i + 1 < p.t.size(); ++i) {
        const double e = 1e-2 * std::min(p.t[i] - p.t[i - 1], p.t[i + 1] - p.t[i]);
        const double left = acceleration(curve, p.t[i], e, -1);
        const double right = acceleration(curve, p.t[i], e, 1);
        const double jump = std::abs(left - right) / (1.0 + std::abs(left) + std::abs(right));
        double& worst = mode == AutoSmoothing::kNone ? worst_plain : worst_smoothed;
        worst = std::max(worst, jump);
      }
    }
  }
  EXPECT_LE(worst_smoothed, 1e-6);
  EXPECT_GT(worst_plain, 0.1);
}

TEST(AutoSmoothing, AutoClampedCurvesStayWithinEachSegment) {
  math::SplitMix64 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    Points p = random_points(rng, 3 + trial % 12);
    if (trial % 3 == 0) std::sort(p.y.begin(), p.y.end());  // monotonic runs without extrema
    const Extrapolation e = trial % 2 == 0 ? Extrapolation::kLinear : Extrapolation::kCyclicOffset;
    const FCurve curve = build(p, HandleType::kAutoClamped, e);
    for (std::size_t i = 0; i + 1 < p.t.size(); ++i) {
      const double lo = std::min(p.y[i], p.y[i + 1]), hi = std::max(p.y[i], p.y[i + 1]);
      for (int s = 1; s < 50; ++s) {
        const double t = p.t[i] + (p.t[i + 1] - p.t[i]) * s / 50.0;
        const double v = curve.evaluate(t);
        EXPECT_GE(v, lo - 1e-9) << "trial " << trial << " segment " << i;
        EXPECT_LE(v, hi + 1e-9) << "trial " << trial << " segment " << i;
      }
    }
  }
}

TEST(AutoSmoothing, AutoHandlesTakeAThirdOfTheirInterval) {
  math::SplitMix64 rng(12);
  const Points p = random_points(rng, 9);
  const FCurve curve = build(p, HandleType::kAutoClamped, Extrapolation::kLinear);
  const auto keys = curve.keys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (i > 0) {
      EXPECT_NEAR(keys[i].time - keys[i].left_handle.x(), (p.t[i] - p.t[i - 1]) / 3.0, 1e-12);
    }
    if (i + 1 < keys.size()) {
      EXPECT_NEAR(keys[i].right_handle.x() - keys[i].time, (p.t[i + 1] - p.t[i]) / 3.0, 1e-12);
      // Collinear through the key (C¹).
      const math::Vec2 key(keys[i].time, keys[i].value);
      const math::Vec2 a = key - keys[i].left_handle, b = keys[i].right_handle - key;
      EXPECT_NEAR(a.x() * b.y() - a.y() * b.x(), 0.0, 1e-9);
    }
  }
}

// A vector handle at the end of a run is solved with it: the curve has zero acceleration there.
TEST(AutoSmoothing, VectorHandlesAtRunEndsGetZeroAcceleration) {
  Points p{{0.0, 1.0, 2.5, 4.0, 5.0, 7.0}, {0.0, 2.0, -1.0, 3.0, 1.0, 2.0}};
  FCurveDesc d;
  d.extrapolation = Extrapolation::kLinear;
  d.auto_smoothing = AutoSmoothing::kContinuousAcceleration;
  for (std::size_t i = 0; i < p.t.size(); ++i) {
    Key k;
    k.time = p.t[i], k.value = p.y[i];
    k.left_type = k.right_type = i == 3 ? HandleType::kVector : HandleType::kAuto;
    d.keys.push_back(k);
  }
  const FCurve curve = FCurve::build(d).value();
  EXPECT_NEAR(acceleration(curve, 4.0, 1e-2, -1), 0.0, 1e-7);
  EXPECT_NEAR(acceleration(curve, 4.0, 1e-2, 1), 0.0, 1e-7);
  // Elsewhere the acceleration is continuous but not zero.
  EXPECT_NEAR(acceleration(curve, 2.5, 1e-2, -1), acceleration(curve, 2.5, 1e-2, 1), 1e-6);
  EXPECT_GT(std::abs(acceleration(curve, 2.5, 1e-2, 1)), 0.1);
  // Without smoothing the vector handles point at the neighbours (a third of the way).
  d.auto_smoothing = AutoSmoothing::kNone;
  const Key plain = FCurve::build(d).value().keys()[3];
  EXPECT_NEAR(plain.left_handle.y(), 3.0 - 4.0 / 3.0, 1e-12);
  EXPECT_NE(curve.keys()[3].left_handle.y(), plain.left_handle.y());
}

// Runs end at keys that are not auto on both sides and at auto-clamped extrema: what lies beyond
// such a key does not move the handles before it.
TEST(AutoSmoothing, RunsEndAtFixedKeys) {
  for (const HandleType boundary :
       {HandleType::kFree, HandleType::kAligned, HandleType::kAutoClamped}) {
    FCurveDesc d;
    d.extrapolation = Extrapolation::kLinear;
    d.auto_smoothing = AutoSmoothing::kContinuousAcceleration;
    const double values[] = {0.0, 1.0, 2.5, 4.0, 2.0, 1.5, 3.0};
    for (int i = 0; i < 7; ++i) {
      Key k;
      k.time = i * 1.5, k.value = values[i];
      k.left_type = k.right_type = i == 3 ? boundary : HandleType::kAuto;
      k.left_handle = {k.time - 0.4, k.value - 0.3};
      k.right_handle = {k.time + 0.6, k.value + 0.1};
      d.keys.push_back(k);
    }
    const FCurve a = FCurve::build(d).value();
    d.keys[5].value = -4.0;  // beyond the boundary key (key 3 is a maximum either way)
    d.keys[6].time = 11.0;
    const FCurve b = FCurve::build(d).value();
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(a.keys()[i].left_handle, b.keys()[i].left_handle) << to_string(boundary) << i;
      EXPECT_EQ(a.keys()[i].right_handle, b.keys()[i].right_handle) << to_string(boundary) << i;
    }
    EXPECT_NE(a.keys()[4].right_handle, b.keys()[4].right_handle);
  }
}

TEST(AutoSmoothing, TwoAutoKeysAreAStraightLine) {
  const Points p{{1.0, 4.0}, {2.0, -1.0}};
  const FCurve curve = build(p, HandleType::kAuto, Extrapolation::kLinear);
  for (double t = 0.0; t <= 5.0; t += 0.25) EXPECT_NEAR(curve.evaluate(t), 2.0 - (t - 1.0), 1e-12);
}

TEST(AutoSmoothing, DefaultIsNoneAndNamesRoundTrip) {
  EXPECT_EQ(FCurveDesc{}.auto_smoothing, AutoSmoothing::kNone);
  EXPECT_EQ(TrackDesc{}.auto_smoothing, AutoSmoothing::kNone);
  for (const AutoSmoothing s : {AutoSmoothing::kNone, AutoSmoothing::kContinuousAcceleration})
    EXPECT_EQ(parse_auto_smoothing(to_string(s)).value(), s);
  EXPECT_EQ(to_string(AutoSmoothing::kContinuousAcceleration), "continuous_acceleration");
  const auto bad = parse_auto_smoothing("CONT_ACCEL");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("none, continuous_acceleration"), std::string::npos);
}

TEST(AutoSmoothing, VectorTracksSmoothEachComponentAndRotationsRefuseIt) {
  math::SplitMix64 rng(13);
  const Points x = random_points(rng, 6);
  Points y = x;
  for (double& v : y.y) v = rng.uniform(-2.0, 2.0);
  TrackDesc d{.name = "ball.location",
              .type = TrackType::kVec2,
              .extrapolation = Extrapolation::kLinear,
              .auto_smoothing = AutoSmoothing::kContinuousAcceleration};
  for (std::size_t i = 0; i < x.t.size(); ++i) {
    TrackKey k;
    k.time = x.t[i];
    k.value = {x.y[i], y.y[i]};
    k.left_type = k.right_type = HandleType::kAuto;
    d.keys.push_back(k);
  }
  const Track track = Track::build(d).value();
  const FCurve cx = build(x, HandleType::kAuto, Extrapolation::kLinear);
  const FCurve cy = build(y, HandleType::kAuto, Extrapolation::kLinear);
  double out[2];
  for (double t = x.t.front() - 1.0; t < x.t.back() + 1.0; t += 0.05) {
    track.evaluate(t, out);
    EXPECT_EQ(out[0], cx.evaluate(t));
    EXPECT_EQ(out[1], cy.evaluate(t));
  }
  TrackDesc q{.name = "head.rotation",
              .type = TrackType::kQuaternion,
              .auto_smoothing = AutoSmoothing::kContinuousAcceleration};
  q.keys = {TrackKey{.time = 0.0, .value = {1, 0, 0, 0}},
            TrackKey{.time = 1.0, .value = {0, 1, 0, 0}}};
  const auto refused = Track::build(q);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("auto_smoothing"), std::string::npos);
  q.auto_smoothing = AutoSmoothing::kNone;
  EXPECT_TRUE(Track::build(q));
}

}  // namespace
}  // namespace kinema::curve
