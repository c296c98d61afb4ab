// Typed tracks: vectors, colours, normals, quaternions, transforms and point arrays.
#include "kinema/curve/track.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinema_test/matchers.hpp"

#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/random_rotation.hpp"

namespace kinema::curve {
namespace {

using math::Quat;
using math::Vec3;

TrackKey key(double t, std::vector<double> v, Interpolation ipo = Interpolation::kBezier) {
  TrackKey k;
  k.time = t;
  k.value = std::move(v);
  k.interpolation = ipo;
  return k;
}

Track build(TrackType type, std::vector<TrackKey> keys,
            Extrapolation e = Extrapolation::kConstant) {
  TrackDesc d;
  d.type = type;
  d.keys = std::move(keys);
  d.extrapolation = e;
  auto t = Track::build(d);
  EXPECT_TRUE(t) << (t ? "" : t.error().to_string());
  return std::move(t).value();
}

Quat quat_at(const Track& track, double t) {
  double q[4];
  track.evaluate(t, q);
  return {q[0], q[1], q[2], q[3]};
}

Vec3 vec_at(const Track& track, double t) {
  double v[3];
  track.evaluate(t, v);
  return {v[0], v[1], v[2]};
}

TEST(Track, VectorComponentsAreTheirOwnFCurves) {
  const Track track =
      build(TrackType::kVec3, {key(0, {0, 1, 2}), key(1, {3, -1, 2}), key(2.5, {1, 0, 5})});
  for (std::size_t c = 0; c < 3; ++c) {
    FCurveDesc d;
    for (const TrackKey& k : track.desc().keys) {
      Key s;
      s.time = k.time;
      s.value = k.value[c];
      d.keys.push_back(s);
    }
    const FCurve curve = FCurve::build(d).value();
    SegmentCursor cursor;
    for (double t = -0.5; t < 3.0; t += 0.01) {
      double v[3];
      track.evaluate(t, v, cursor);
      EXPECT_DOUBLE_EQ(v[c], curve.evaluate(t));
    }
  }
  EXPECT_EQ(track.width(), 3u);
}

TEST(Track, ColoursBlendInLinearLight) {
  // Black to white sRGB: halfway in linear light is linear 0.5, which is sRGB 0.7354.
  TrackDesc d;
  d.type = TrackType::kColor;
  d.keys = {key(0, {0, 0, 0}, Interpolation::kLinear), key(1, {1, 1, 1}, Interpolation::kLinear)};
  d.color.key_encoding = ColorEncoding::kSrgb;
  d.color.output_encoding = ColorEncoding::kSrgb;
  const Track linear_light = Track::build(d).value();
  double rgb[3];
  linear_light.evaluate(0.5, rgb);
  EXPECT_NEAR(rgb[0], linear_to_srgb(0.5), 1e-15);
  EXPECT_NEAR(rgb[0], 0.735356983, 1e-9);
  d.color.interpolate_encoded = true;
  Track::build(d).value().evaluate(0.5, rgb);
  EXPECT_NEAR(rgb[1], 0.5, 1e-15);
  // sRGB round trip.
  for (double x = -0.2; x <= 1.2; x += 0.01)
    EXPECT_NEAR(srgb_to_linear(linear_to_srgb(x)), x, 1e-14);
}

TEST(Track, ColoursStayInGamut) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (Interpolation ipo : {Interpolation::kBezier, Interpolation::kBack, Interpolation::kElastic,
                            Interpolation::kCatmullRom, Interpolation::kLinear}) {
    std::vector<TrackKey> keys;
    for (int i = 0; i < 6; ++i) keys.push_back(key(i * 0.4, {u(rng), u(rng), u(rng), u(rng)}, ipo));
    for (TrackKey& k : keys)
      k.left_type = k.right_type = HandleType::kAuto;  // overshooting handles
    const Track track = build(TrackType::kColor, keys);
    for (double t = 0; t <= 2.0; t += 0.001) {
      double rgba[4];
      track.evaluate(t, rgba);
      for (double c : rgba) {
        EXPECT_GE(c, 0.0);
        EXPECT_LE(c, 1.0);
      }
    }
  }
}

TEST(Track, NormalsStayUnitForEveryInterpolation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (Interpolation ipo :
       {Interpolation::kLinear, Interpolation::kBezier, Interpolation::kSine, Interpolation::kBack,
        Interpolation::kElastic, Interpolation::kCatmullRom, Interpolation::kKochanekBartels,
        Interpolation::kConstant}) {
    std::vector<TrackKey> keys;
    for (int i = 0; i < 7; ++i)
      keys.push_back(key(i * 0.3 + (i % 2) * 0.1, {g(rng), g(rng), g(rng)}, ipo));
    for (Extrapolation e :
         {Extrapolation::kConstant, Extrapolation::kLinear, Extrapolation::kCyclic}) {
      const Track track = build(TrackType::kNormal, keys, e);
      for (double t = -1.0; t <= 3.5; t += 0.003) EXPECT_NEAR(vec_at(track, t).norm(), 1.0, 1e-12);
      for (const TrackKey& k : track.desc().keys) {
        EXPECT_VECTOR_NEAR(vec_at(track, k.time), Vec3(k.value[0], k.value[1], k.value[2]), 1e-12);
      }
    }
  }
}

TEST(Track, LinearNormalsTurnAtConstantSpeedOnTheGreatCircle) {
  const Track track =
      build(TrackType::kNormal, {key(0, {1, 0, 0}, Interpolation::kLinear), key(2, {0, 1, 1})});
  const double total = std::acos(Vec3(1, 0, 0).dot(Vec3(0, 1, 1).normalized()));
  for (double t = 0.1; t < 2.0; t += 0.1) {
    EXPECT_NEAR(std::acos(std::clamp(vec_at(track, t).dot(Vec3(1, 0, 0)), -1.0, 1.0)),
                total * t / 2.0, 1e-12);
    EXPECT_NEAR(vec_at(track, t).dot(Vec3(0, 1, -1)), 0.0, 1e-12);  // stays in the plane
  }
}

TEST(Track, SmoothNormalsHaveContinuousVelocity) {
  const Track track = build(TrackType::kNormal, {key(0, {1, 0, 0}), key(1, {0, 1, 0}),
                                                 key(2.5, {0, 0.3, 1}), key(3, {-1, 0, 0.2})});
  for (double k : {1.0, 2.5}) {
    const double h = 1e-6;
    const Vec3 left = (vec_at(track, k) - vec_at(track, k - h)) / h;
    const Vec3 right = (vec_at(track, k + h) - vec_at(track, k)) / h;
    EXPECT_VECTOR_NEAR(left, right, 1e-4);
  }
}

TEST(Track, OppositeNormalsAreRejected) {
  TrackDesc d;
  d.type = TrackType::kNormal;
  d.keys = {key(0, {0, 0, 1}), key(1, {0, 0, -2})};
  const auto t = Track::build(d);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("key 1"), std::string::npos);
  d.keys = {key(0, {0, 0, 0})};
  EXPECT_FALSE(Track::build(d));
}

TEST(Track, SlerpQuaternionsTurnAtConstantAngularSpeed) {
  math::SplitMix64 rng(3);
  const Quat a = math::random_rotation(rng), b = math::random_rotation(rng),
             c = math::random_rotation(rng);
  // c is given with a flipped sign: the track still takes the short way.
  const Track track = build(TrackType::kQuaternion,
                            {key(0, {a.w(), a.x(), a.y(), a.z()}, Interpolation::kLinear),
                             key(1, {b.w(), b.x(), b.y(), b.z()}, Interpolation::kLinear),
                             key(3, {-c.w(), -c.x(), -c.y(), -c.z()}, Interpolation::kLinear)});
  const double step = 0.01;
  const double speed1 = a.angularDistance(b);  // radians per second over [0, 1]
  const double speed2 = b.angularDistance(c) / 2.0;
  for (double t = 0; t + step <= 3.0 + 1e-9; t += step) {
    const double turned = quat_at(track, t).angularDistance(quat_at(track, t + step));
    if (t + step <= 1.0 + 1e-9) {
      EXPECT_NEAR(turned, speed1 * step, 1e-10);
    } else if (t >= 1.0 - 1e-9) {
      EXPECT_NEAR(turned, speed2 * step, 1e-10);
    }
  }
  EXPECT_ROTATION_NEAR(quat_at(track, 3.0), c, 1e-15);
}

TEST(Track, EveryRotationInterpolationPassesThroughItsKeysAndStaysUnit) {
  math::SplitMix64 rng(5);
  for (Interpolation ipo : {Interpolation::kLinear, Interpolation::kSquad, Interpolation::kBezier,
                            Interpolation::kSpline, Interpolation::kCatmullRom,
                            Interpolation::kQuad, Interpolation::kConstant}) {
    std::vector<TrackKey> keys;
    Quat q = math::random_rotation(rng);
    for (int i = 0; i < 6; ++i) {
      keys.push_back(key(i * 0.5 + (i == 3 ? 0.2 : 0.0), {q.w(), q.x(), q.y(), q.z()}, ipo));
      q = q * math::exp(Quat(0, 0.4, -0.2, 0.3));
    }
    const Track track = build(TrackType::kQuaternion, keys, Extrapolation::kLinear);
    for (const TrackKey& k : keys) {
      EXPECT_ROTATION_NEAR(quat_at(track, k.time),
                           Quat(k.value[0], k.value[1], k.value[2], k.value[3]), 1e-12)
          << to_string(ipo);
    }
    for (double t = -0.5; t < 3.5; t += 0.01) EXPECT_NEAR(quat_at(track, t).norm(), 1.0, 1e-12);
  }
}

TEST(Track, LinearExtrapolationKeepsTurning) {
  const Quat a = Quat::Identity();
  const Quat b(Eigen::AngleAxisd(0.5, Vec3::UnitZ()));
  const Track track =
      build(TrackType::kQuaternion,
            {key(0, {1, 0, 0, 0}, Interpolation::kLinear), key(1, {b.w(), b.x(), b.y(), b.z()})},
            Extrapolation::kLinear);
  EXPECT_ROTATION_NEAR(quat_at(track, 2.0), Quat(Eigen::AngleAxisd(1.0, Vec3::UnitZ())), 1e-12);
  EXPECT_ROTATION_NEAR(quat_at(track, -1.0), Quat(Eigen::AngleAxisd(-0.5, Vec3::UnitZ())), 1e-12);
  (void)a;
}

TEST(Track, CyclicOffsetRotationsCompoundPerCycle) {
  const Quat b(Eigen::AngleAxisd(0.3, Vec3::UnitY()));
  const Quat c(Eigen::AngleAxisd(0.7, Vec3::UnitY()));
  const Track track = build(TrackType::kQuaternion,
                            {key(0, {1, 0, 0, 0}, Interpolation::kSquad),
                             key(0.5, {b.w(), b.x(), b.y(), b.z()}, Interpolation::kSquad),
                             key(1, {c.w(), c.x(), c.y(), c.z()})},
                            Extrapolation::kCyclicOffset);
  for (double t : {0.1, 0.35, 0.8}) {
    EXPECT_ROTATION_NEAR(quat_at(track, t + 2.0), c * c * quat_at(track, t), 1e-12);
    EXPECT_ROTATION_NEAR(quat_at(track, t - 1.0), c.conjugate() * quat_at(track, t), 1e-12);
  }
}

TEST(Track, TransformsInterpolateTranslationAndRotation) {
  const Quat r(Eigen::AngleAxisd(1.0, Vec3::UnitX()));
  const Track track =
      build(TrackType::kTransform, {key(0, {0, 0, 0, 1, 0, 0, 0}, Interpolation::kLinear),
                                    key(2, {2, 4, -2, r.w(), r.x(), r.y(), r.z()})});
  double v[7];
  track.evaluate(0.5, v);
  EXPECT_NEAR(v[0], 0.5, 1e-15);
  EXPECT_NEAR(v[1], 1.0, 1e-15);
  EXPECT_NEAR(v[2], -0.5, 1e-15);
  EXPECT_ROTATION_NEAR(Quat(v[3], v[4], v[5], v[6]), Quat(Eigen::AngleAxisd(0.25, Vec3::UnitX())),
                       1e-14);
  EXPECT_EQ(track.width(), 7u);
}

TEST(Track, PointArraysAnimateEveryPoint) {
  // Two control points of a path moving independently.
  const Track track = build(TrackType::kPoints, {key(0, {0, 0, 0, 1, 1, 1}, Interpolation::kLinear),
                                                 key(1, {1, 0, 0, 1, 3, 1})});
  EXPECT_EQ(track.width(), 6u);
  double v[6];
  track.evaluate(0.25, v);
  EXPECT_NEAR(v[0], 0.25, 1e-15);
  EXPECT_NEAR(v[4], 1.5, 1e-15);
  TrackDesc bad;
  bad.type = TrackType::kPoints;
  bad.keys = {key(0, {0, 0, 0, 1})};
  EXPECT_FALSE(Track::build(bad));
}

TEST(Track, BadDescriptionsSayWhy) {
  TrackDesc d;
  d.name = "arm.rotation";
  d.type = TrackType::kVec3;
  EXPECT_FALSE(Track::build(d));  // no keys
  d.keys = {key(0, {0, 0, 0}), key(1, {0, 0})};
  auto t = Track::build(d);
  ASSERT_FALSE(t);
  EXPECT_EQ(t.error().message,
            "track 'arm.rotation': key 1: the value has 2 numbers; a vec3 track takes 3");
  d.keys = {key(1, {0, 0, 0}), key(1, {0, 0, 1})};
  EXPECT_FALSE(Track::build(d));
  d.keys = {key(0, {0, 0, 0}, Interpolation::kSpline), key(1, {0, 0, 1})};
  EXPECT_FALSE(Track::build(d));
  d.keys = {key(0, {0, 0, 0}), key(1, {0, NAN, 1})};
  EXPECT_FALSE(Track::build(d));
  d.keys = {key(0, {0, 0, 0}), key(1, {0, 0, 1})};
  d.keys[0].right_type = HandleType::kFree;
  t = Track::build(d);
  ASSERT_FALSE(t);
  EXPECT_NE(t.error().message.find("handle_right"), std::string::npos);
  TrackDesc colour;
  colour.type = TrackType::kColor;
  colour.keys = {key(0, {0, 0})};
  EXPECT_FALSE(Track::build(colour));
}

TEST(Track, TypeNamesRoundTrip) {
  for (int i = 0; i <= static_cast<int>(TrackType::kPoints); ++i) {
    const auto type = static_cast<TrackType>(i);
    EXPECT_EQ(parse_track_type(to_string(type)).value(), type);
  }
  EXPECT_FALSE(parse_track_type("matrix"));
}

}  // namespace
}  // namespace kinema::curve
