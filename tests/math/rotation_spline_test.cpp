#include "kinema/math/rotation_spline.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

struct Keys {
  std::vector<double> times;
  std::vector<Quat> rotations;
};

Keys make_keys() {
  SplitMix64 rng(51);
  Keys k;
  double t = 0.0;
  Quat q = Quat::Identity();
  for (int i = 0; i < 8; ++i) {
    k.times.push_back(t);
    k.rotations.push_back(q);
    t += rng.uniform(0.3, 1.2);  // non-uniform spacing
    q = multiply(
        q, quat_from_rotvec(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))));
  }
  return k;
}

// Angular velocity and acceleration by finite differences on evaluate().
Vec3 velocity(const RotationSpline& s, double t, double h) {
  return angular_velocity_world(s.evaluate(t - h), s.evaluate(t + h), 2 * h);
}

TEST(RotationSpline, BothKindsInterpolateTheKeys) {
  const Keys k = make_keys();
  for (auto kind : {RotationSplineKind::kC1Hermite, RotationSplineKind::kC2BSpline}) {
    auto s = RotationSpline::build(k.times, k.rotations, {.kind = kind});
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_LE(s->key_error(), 1e-12);
    for (std::size_t i = 0; i < k.times.size(); ++i) {
      EXPECT_ROTATION_NEAR(s->evaluate(k.times[i]), k.rotations[i], 1e-12);
    }
    EXPECT_NEAR(norm(s->evaluate(0.77)), 1.0, 1e-14);
    // Held outside the key range.
    EXPECT_ROTATION_NEAR(s->evaluate(-5.0), k.rotations.front(), 1e-12);
    EXPECT_ROTATION_NEAR(s->evaluate(1e3), k.rotations.back(), 1e-12);
  }
}

TEST(RotationSpline, C1HasContinuousAngularVelocity) {
  const Keys k = make_keys();
  auto s = RotationSpline::build(k.times, k.rotations, {.kind = RotationSplineKind::kC1Hermite});
  ASSERT_TRUE(s);
  const double h = 1e-6;
  for (std::size_t i = 1; i + 1 < k.times.size(); ++i) {
    const double t = k.times[i];
    const Vec3 left = angular_velocity_world(s->evaluate(t - h), s->evaluate(t), h);
    const Vec3 right = angular_velocity_world(s->evaluate(t), s->evaluate(t + h), h);
    EXPECT_VECTOR_NEAR(left, right, 1e-4) << "key " << i;
  }
}

TEST(RotationSpline, C2HasContinuousAngularAcceleration) {
  const Keys k = make_keys();
  auto c2 = RotationSpline::build(k.times, k.rotations, {.kind = RotationSplineKind::kC2BSpline});
  auto c1 = RotationSpline::build(k.times, k.rotations, {.kind = RotationSplineKind::kC1Hermite});
  ASSERT_TRUE(c2);
  ASSERT_TRUE(c1);
  const double h = 1e-4;
  double jump_c2 = 0.0, jump_c1 = 0.0;
  for (std::size_t i = 1; i + 1 < k.times.size(); ++i) {
    const double t = k.times[i];
    for (const auto* s : {&c2.value(), &c1.value()}) {
      // One-sided second differences of velocity.
      const Vec3 acc_left = (velocity(*s, t - h, h / 10) - velocity(*s, t - 2 * h, h / 10)) / h;
      const Vec3 acc_right = (velocity(*s, t + 2 * h, h / 10) - velocity(*s, t + h, h / 10)) / h;
      const double jump = (acc_left - acc_right).norm();
      (s == &c2.value() ? jump_c2 : jump_c1) = std::max(s == &c2.value() ? jump_c2 : jump_c1, jump);
    }
  }
  EXPECT_LT(jump_c2, 0.05);          // continuous up to the O(h) difference error
  EXPECT_GT(jump_c1, 10 * jump_c2);  // the C¹ spline really jumps: the test can tell them apart
}

TEST(RotationSpline, RejectsBadInput) {
  const std::vector<Quat> two{Quat::Identity(), Quat::Identity()};
  EXPECT_FALSE(
      RotationSpline::build(std::vector<double>{0.0}, std::vector<Quat>{Quat::Identity()}));
  EXPECT_FALSE(RotationSpline::build(std::vector<double>{0.0, 1.0, 2.0}, two));
  EXPECT_FALSE(RotationSpline::build(std::vector<double>{1.0, 1.0}, two));
  EXPECT_FALSE(RotationSpline::build(std::vector<double>{0.0, std::nan("")}, two));
  const auto zero = RotationSpline::build(std::vector<double>{0.0, 1.0},
                                          std::vector<Quat>{Quat::Identity(), Quat(0, 0, 0, 0)});
  ASSERT_FALSE(zero);
  EXPECT_EQ(zero.error().code, core::ErrorCode::kInvalidArgument);
}

TEST(RotationSpline, TwoKeysFollowTheGreatCircle) {
  const Quat b = quat_from_axis_angle({Vec3(1, 1, 0), 1.2});
  for (auto kind : {RotationSplineKind::kC1Hermite, RotationSplineKind::kC2BSpline}) {
    auto s = RotationSpline::build(std::vector<double>{0.0, 2.0},
                                   std::vector<Quat>{Quat::Identity(), b}, {.kind = kind});
    ASSERT_TRUE(s);
    // Any point is a rotation about the same axis.
    const AxisAngle aa = axis_angle_from_quat(s->evaluate(0.6));
    EXPECT_VECTOR_NEAR(aa.axis, Vec3(1, 1, 0).normalized(), 1e-12);
  }
}

}  // namespace
}  // namespace kinema::math
