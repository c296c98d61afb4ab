#include "kinema/curve/fcurve.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace kinema::curve {
namespace {

Key key(double t, double v, Interpolation ipo = Interpolation::kBezier,
        HandleType type = HandleType::kAutoClamped) {
  Key k;
  k.time = t;
  k.value = v;
  k.interpolation = ipo;
  k.left_type = k.right_type = type;
  return k;
}

TEST(FCurve, PassesThroughItsKeys) {
  FCurveDesc d;
  d.keys = {key(0, 1), key(1, 3), key(2.5, -1), key(4, 0, Interpolation::kLinear), key(5, 2)};
  const auto c = FCurve::build(d);
  ASSERT_TRUE(c);
  for (const Key& k : d.keys) EXPECT_DOUBLE_EQ(c->evaluate(k.time), k.value);
}

TEST(FCurve, ConstantAndLinearSegments) {
  FCurveDesc d;
  d.keys = {key(0, 1, Interpolation::kConstant), key(2, 5, Interpolation::kLinear), key(4, 9)};
  const auto c = FCurve::build(d).value();
  EXPECT_DOUBLE_EQ(c.evaluate(1.999), 1.0);
  EXPECT_DOUBLE_EQ(c.evaluate(3.0), 7.0);
}

TEST(FCurve, AutoClampedDoesNotOvershoot) {
  // A step up and a plateau: auto-clamped handles keep the curve within the key values and flat at
  // the extremum; plain auto handles overshoot.
  FCurveDesc clamped;
  clamped.keys = {key(0, 0), key(1, 1), key(2, 1), key(3, 0)};
  FCurveDesc free_auto = clamped;
  for (Key& k : free_auto.keys) k.left_type = k.right_type = HandleType::kAuto;
  const auto c = FCurve::build(clamped).value();
  const auto a = FCurve::build(free_auto).value();
  double max_c = -1e9, max_a = -1e9;
  for (int i = 0; i <= 300; ++i) {
    const double t = i / 100.0;
    max_c = std::max(max_c, c.evaluate(t));
    max_a = std::max(max_a, a.evaluate(t));
  }
  EXPECT_LE(max_c, 1.0 + 1e-12);
  EXPECT_GT(max_a, 1.0 + 1e-3);
  EXPECT_DOUBLE_EQ(c.keys()[1].right_handle.y(), 1.0);
}

TEST(FCurve, VectorHandlesMakeStraightSegments) {
  FCurveDesc d;
  d.keys = {key(0, 0, Interpolation::kBezier, HandleType::kVector),
            key(3, 6, Interpolation::kBezier, HandleType::kVector)};
  const auto c = FCurve::build(d).value();
  for (double t : {0.5, 1.0, 2.2}) EXPECT_NEAR(c.evaluate(t), 2.0 * t, 1e-12);
}

TEST(FCurve, LongFreeHandlesAreShortenedSoTimeStaysMonotonic) {
  FCurveDesc d;
  d.keys = {key(0, 0, Interpolation::kBezier, HandleType::kFree),
            key(1, 1, Interpolation::kBezier, HandleType::kFree)};
  d.keys[0].right_handle = {3.0, 0.0};  // three times the segment
  d.keys[1].left_handle = {-2.0, 1.0};
  const auto c = FCurve::build(d).value();
  double previous = c.evaluate(0.0);
  for (int i = 1; i <= 1000; ++i) {
    const double v = c.evaluate(i / 1000.0);
    EXPECT_GE(v,
              previous - 1e-12);  // this S-curve rises monotonically once the handles are clamped
    previous = v;
  }
}

TEST(FCurve, Extrapolation) {
  FCurveDesc d;
  d.keys = {key(0, 0, Interpolation::kLinear), key(1, 2, Interpolation::kLinear)};
  d.extrapolation = Extrapolation::kLinear;
  const auto lin = FCurve::build(d).value();
  EXPECT_DOUBLE_EQ(lin.evaluate(-1.0), -2.0);
  EXPECT_DOUBLE_EQ(lin.evaluate(3.0), 6.0);
  d.extrapolation = Extrapolation::kConstant;
  const auto hold = FCurve::build(d).value();
  EXPECT_DOUBLE_EQ(hold.evaluate(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(hold.evaluate(3.0), 2.0);
  // Bézier ends extrapolate along their handles.
  FCurveDesc b;
  b.keys = {key(0, 0, Interpolation::kBezier, HandleType::kFree),
            key(1, 1, Interpolation::kBezier, HandleType::kFree)};
  b.keys[0].left_handle = {-0.5, -1.0};
  b.keys[1].right_handle = {1.5, 1.0};
  b.extrapolation = Extrapolation::kLinear;
  const auto bz = FCurve::build(b).value();
  EXPECT_DOUBLE_EQ(bz.evaluate(-1.0), -2.0);
  EXPECT_DOUBLE_EQ(bz.evaluate(2.0), 1.0);
}

TEST(FCurve, EasingSegments) {
  FCurveDesc d;
  d.keys = {key(0, 0, Interpolation::kQuad), key(2, 4)};
  d.keys[0].easing = EasingMode::kIn;
  const auto c = FCurve::build(d).value();
  EXPECT_NEAR(c.evaluate(1.0), 1.0, 1e-15);  // 4 · (1/2)²
}

TEST(FCurve, RejectsBadKeys) {
  EXPECT_FALSE(FCurve::build({}));
  FCurveDesc d;
  d.keys = {key(0, 0), key(0, 1)};
  const auto r = FCurve::build(d);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("key 1"), std::string::npos);
  d.keys = {key(0, std::nan("")), key(1, 1)};
  EXPECT_FALSE(FCurve::build(d));
  d.keys = {key(0, 0), key(1, 1)};
  d.keys[1].left_handle = {std::nan(""), 0};
  EXPECT_FALSE(FCurve::build(d));
}

TEST(FCurve, SingleKeyIsConstant) {
  FCurveDesc d;
  d.keys = {key(3, 7)};
  d.extrapolation = Extrapolation::kLinear;
  const auto c = FCurve::build(d).value();
  EXPECT_DOUBLE_EQ(c.evaluate(-10), 7.0);
  EXPECT_DOUBLE_EQ(c.evaluate(10), 7.0);
}

TEST(FCurve, NamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(Interpolation::kElastic); ++i) {
    const auto ipo = static_cast<Interpolation>(i);
    EXPECT_EQ(parse_interpolation(to_string(ipo)).value(), ipo);
  }
  for (int i = 0; i <= static_cast<int>(HandleType::kAutoClamped); ++i) {
    const auto h = static_cast<HandleType>(i);
    EXPECT_EQ(parse_handle_type(to_string(h)).value(), h);
  }
  EXPECT_EQ(parse_extrapolation("linear").value(), Extrapolation::kLinear);
  EXPECT_FALSE(parse_interpolation("nurbs"));
  EXPECT_NE(parse_handle_type("smooth").error().message.find("auto_clamped"), std::string::npos);
}

}  // namespace
}  // namespace kinema::curve

namespace kinema::curve {
namespace {

TEST(FCurve, CursorAndBatchSamplingAgreeWithRandomAccess) {
  FCurveDesc d;
  double t = 0.0;
  for (int i = 0; i < 50; ++i) {
    d.keys.push_back(
        key(t, std::sin(0.7 * i), i % 3 == 0 ? Interpolation::kLinear : Interpolation::kBezier));
    t += 0.25 + 0.1 * (i % 4);
  }
  d.extrapolation = Extrapolation::kLinear;
  const auto c = FCurve::build(d).value();
  std::vector<double> times;
  for (int i = 0; i < 2000; ++i) times.push_back(-1.0 + (t + 2.0) * i / 1999.0);
  std::vector<double> batch(times.size());
  c.evaluate(times, batch);
  SegmentCursor cursor;
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_EQ(batch[i], c.evaluate(times[i]));
    // Jumping around (backwards, far) with one cursor still gives the same values.
    const double jump = times[(i * 7919) % times.size()];
    EXPECT_EQ(c.evaluate(jump, cursor), c.evaluate(jump));
  }
}

}  // namespace
}  // namespace kinema::curve

namespace kinema::curve {
namespace {

TEST(FCurve, CyclicExtrapolationRepeatsTheKeyRange) {
  FCurveDesc d;
  d.keys = {key(1, 0, Interpolation::kLinear), key(2, 1, Interpolation::kLinear),
            key(3, 4, Interpolation::kLinear)};
  d.extrapolation = Extrapolation::kCyclic;
  const auto saw = FCurve::build(d).value();
  for (double t : {1.25, 1.5, 2.5, 2.9}) {
    for (int cycle : {-3, -1, 1, 2, 5})
      EXPECT_NEAR(saw.evaluate(t + 2.0 * cycle), saw.evaluate(t), 1e-12) << t;
  }
  // With an offset each cycle adds last − first = 4: a staircase that stays continuous.
  d.extrapolation = Extrapolation::kCyclicOffset;
  const auto stairs = FCurve::build(d).value();
  EXPECT_NEAR(stairs.evaluate(4.0), 5.0, 1e-12);         // 2.0 + one cycle: 1 + 4
  EXPECT_NEAR(stairs.evaluate(0.0), -4.0 + 1.0, 1e-12);  // 2.0 − one cycle
  EXPECT_NEAR(stairs.evaluate(5.0), 8.0, 1e-12);         // the last key of the next cycle
  EXPECT_NEAR(stairs.evaluate(3.0 + 1e-9), 4.0, 1e-8);
  EXPECT_NEAR(stairs.evaluate(1.0 - 1e-9), 0.0, 1e-8);
}

TEST(FCurve, CyclicAutoHandlesSeeTheOtherEnd) {
  // Through the cycle the first key's neighbours are the second key and the second-to-last key
  // shifted back by one period: a rising offset cycle gets a sloped (not flat) first handle.
  FCurveDesc d;
  d.keys = {key(0, 0, Interpolation::kBezier, HandleType::kAuto),
            key(10, 5, Interpolation::kBezier, HandleType::kAuto),
            key(20, 10, Interpolation::kBezier, HandleType::kAuto)};
  d.extrapolation = Extrapolation::kCyclicOffset;
  const auto c = FCurve::build(d).value();
  EXPECT_NEAR(c.keys()[0].right_handle.y() / (c.keys()[0].right_handle.x() - c.keys()[0].time), 0.5,
              1e-12);
  d.extrapolation = Extrapolation::kConstant;
  EXPECT_EQ(FCurve::build(d).value().keys()[0].right_handle.y(), 0.0);  // held: flat
}

}  // namespace
}  // namespace kinema::curve
