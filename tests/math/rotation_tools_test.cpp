// Averaging, random rotations, rotation between vectors, swing–twist.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/math/rotation_average.hpp"
#include "kinema/math/swing_twist.hpp"

namespace kinema::math {
namespace {

TEST(Average, IdenticalInputsReturnTheInputWhateverTheSigns) {
  const Quat q = quat_from_axis_angle({Vec3(1, -2, 0.5), 2.5});
  const std::vector<Quat> same{q, Quat(-q.coeffs()), q, scale(q, 3.0)};
  auto mean = average_rotations(same);
  ASSERT_TRUE(mean);
  EXPECT_ROTATION_NEAR(mean.value(), q, 1e-14);
}

TEST(Average, SymmetricSpreadAveragesToTheCentre) {
  const Quat centre = quat_from_axis_angle({Vec3(0, 0, 1), 0.7});
  std::vector<Quat> qs;
  for (const Vec3& d : {Vec3(0.2, 0, 0), Vec3(-0.2, 0, 0), Vec3(0, 0.3, 0), Vec3(0, -0.3, 0)}) {
    qs.push_back(multiply(centre, quat_from_rotvec(d)));
  }
  EXPECT_ROTATION_NEAR(average_rotations(qs).value(), centre, 1e-14);
  // Weights pull the mean towards the heavier rotation; all weight on one returns it.
  const std::vector<double> w{1, 0, 0, 0};
  EXPECT_ROTATION_NEAR(average_rotations(qs, w).value(), qs[0], 1e-14);
}

TEST(Average, RejectsBadInput) {
  const std::vector<Quat> one{Quat::Identity()};
  EXPECT_FALSE(average_rotations({}));
  EXPECT_FALSE(average_rotations(one, std::vector<double>{1, 2}));
  EXPECT_FALSE(average_rotations(one, std::vector<double>{-1}));
  EXPECT_FALSE(average_rotations(one, std::vector<double>{0}));
  EXPECT_FALSE(average_rotations(std::vector<Quat>{Quat(0, 0, 0, 0)}));
}

TEST(RandomRotation, DeterministicAndUniform) {
  SplitMix64 a(7), b(7);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(random_rotation(a).coeffs(), random_rotation(b).coeffs());
  // Uniform on SO(3): E[w²] = E[x²] = 1/4 and the rotation angle has density (1 − cos θ)/π,
  // whose mean is π/2 + 2/π.
  SplitMix64 rng(8);
  const int n = 200000;
  Vec4 second = Vec4::Zero();
  double mean_angle = 0.0;
  for (int i = 0; i < n; ++i) {
    const Quat q = random_rotation(rng);
    EXPECT_NEAR(norm(q), 1.0, 1e-15);
    second += q.coeffs().cwiseAbs2();
    mean_angle += axis_angle_from_quat(q).angle;
  }
  second /= n;
  mean_angle /= n;
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(second[k], 0.25, 0.005);
  EXPECT_NEAR(mean_angle, kHalfPi + 2.0 / kPi, 0.01);
  EXPECT_GE(rng.uniform(), 0.0);
}

TEST(RotationBetween, MapsFromOntoTo) {
  SplitMix64 rng(9);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Vec3 b(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const Quat q = rotation_between(a, b);
    EXPECT_VECTOR_NEAR(rotate(q, a.normalized()), b.normalized(), 1e-14);
    // Smallest rotation: its axis is perpendicular to both.
    EXPECT_NEAR(q.vec().dot(a), 0.0, 1e-14);
  }
  for (const Vec3& a :
       {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()), Vec3(1, 1, 1)}) {
    const Quat q = rotation_between(a, -a);
    EXPECT_VECTOR_NEAR(rotate(q, a), -a, 1e-14);
  }
  EXPECT_ROTATION_NEAR(rotation_between(Vec3::Zero(), Vec3::UnitX()), Quat::Identity(), 0.0);
  EXPECT_ROTATION_NEAR(rotation_between(Vec3::UnitX(), Vec3::UnitX()), Quat::Identity(), 0.0);
}

TEST(SwingTwist, RecomposesWithTwistAboutTheAxis) {
  SplitMix64 rng(10);
  const Vec3 axis = Vec3(0.2, 1, -0.3).normalized();
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_rotation(rng);
    const SwingTwist st = swing_twist(q, axis);
    EXPECT_ROTATION_NEAR(multiply(st.swing, st.twist), q, 1e-14);
    EXPECT_NEAR(st.twist.vec().normalized().cross(axis).norm(), 0.0, 1e-12);
    EXPECT_NEAR(st.swing.vec().dot(axis), 0.0, 1e-14);  // swing axis ⟂ axis
  }
  const Quat pure_twist = quat_from_axis_angle({axis, 0.8});
  EXPECT_NEAR(twist_angle(pure_twist, axis), 0.8, 1e-15);
  EXPECT_NEAR(twist_angle(quat_from_axis_angle({axis, -2.9}), axis), -2.9, 1e-14);
  // A half-turn perpendicular to the axis: no twist.
  const Vec3 perpendicular = axis.cross(Vec3::UnitX()).normalized();
  const SwingTwist st = swing_twist(quat_from_axis_angle({perpendicular, kPi}), axis);
  EXPECT_ROTATION_NEAR(st.twist, Quat::Identity(), 1e-12);
}

}  // namespace
}  // namespace kinema::math
