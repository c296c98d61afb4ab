#include "kinema/math/quaternion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {
namespace {

Quat random_quat(SplitMix64& rng, double scale_range = 3.0) {
  return {rng.uniform(-scale_range, scale_range), rng.uniform(-scale_range, scale_range),
          rng.uniform(-scale_range, scale_range), rng.uniform(-scale_range, scale_range)};
}

// The lecture's product, written out: [s1 s2 − v1·v2, s1 v2 + s2 v1 + v1 × v2].
Quat lecture_product(const Quat& q, const Quat& p) {
  const double s1 = q.w(), s2 = p.w();
  const Vec3 v1 = q.vec(), v2 = p.vec();
  const Vec3 v = s1 * v2 + s2 * v1 + v1.cross(v2);
  return {s1 * s2 - v1.dot(v2), v.x(), v.y(), v.z()};
}

TEST(Quaternion, ProductMatchesTheLectureFormula) {
  SplitMix64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng);
    const Quat p = random_quat(rng);
    EXPECT_NEAR((multiply(q, p).coeffs() - lecture_product(q, p).coeffs()).norm(), 0.0, 1e-12);
  }
  // i j = k, j i = −k (Hamilton).
  const Quat i(0, 1, 0, 0), j(0, 0, 1, 0);
  EXPECT_VECTOR_NEAR(multiply(i, j).coeffs(), Quat(0, 0, 0, 1).coeffs(), 0.0);
  EXPECT_VECTOR_NEAR(multiply(j, i).coeffs(), Quat(0, 0, 0, -1).coeffs(), 0.0);
  EXPECT_VECTOR_NEAR(multiply(i, i).coeffs(), Quat(-1, 0, 0, 0).coeffs(), 0.0);
}

TEST(Quaternion, AdditionScalingConjugateNorm) {
  const Quat q(1, 2, 3, 4), p(-1, 0.5, 2, 0);
  EXPECT_VECTOR_NEAR(add(q, p).coeffs(), Quat(0, 2.5, 5, 4).coeffs(), 0.0);
  EXPECT_VECTOR_NEAR(subtract(q, p).coeffs(), Quat(2, 1.5, 1, 4).coeffs(), 0.0);
  EXPECT_VECTOR_NEAR(scale(q, 2).coeffs(), Quat(2, 4, 6, 8).coeffs(), 0.0);
  EXPECT_VECTOR_NEAR(conjugate(q).coeffs(), Quat(1, -2, -3, -4).coeffs(), 0.0);
  EXPECT_DOUBLE_EQ(squared_norm(q), 30.0);
  EXPECT_DOUBLE_EQ(norm(q), std::sqrt(30.0));
  EXPECT_DOUBLE_EQ(dot(q, p), -1 + 1 + 6);
  // ‖q p‖ = ‖q‖ ‖p‖ and conj(q p) = conj(p) conj(q).
  EXPECT_NEAR(norm(multiply(q, p)), norm(q) * norm(p), 1e-12);
  EXPECT_VECTOR_NEAR(conjugate(multiply(q, p)).coeffs(),
                     multiply(conjugate(p), conjugate(q)).coeffs(), 1e-12);
  EXPECT_NEAR(norm(Quat(1e200, 1e200, 0, 0)), std::sqrt(2.0) * 1e200, 1e186);
}

TEST(Quaternion, InverseOfNonUnitQuaternions) {
  SplitMix64 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng, 10.0);
    EXPECT_VECTOR_NEAR(multiply(q, inverse(q)).coeffs(), Quat::Identity().coeffs(), 1e-14);
    EXPECT_VECTOR_NEAR(multiply(inverse(q), q).coeffs(), Quat::Identity().coeffs(), 1e-14);
  }
}

TEST(Quaternion, RotationPreservesLengthAndMatchesMatrix) {
  SplitMix64 rng(3);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng);  // non-unit: rotate() divides it out
    const Vec3 v(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-5, 5));
    const Vec3 r = rotate(q, v);
    EXPECT_NEAR(r.norm(), v.norm(), 1e-12 * v.norm());
    EXPECT_VECTOR_NEAR(r, matrix_from_quat(normalized(q)) * v, 1e-12);
    EXPECT_VECTOR_NEAR(rotate_unit(normalized(q), v), r, 1e-12);
  }
  // 90° about z takes x to y (right hand rule, active rotation).
  const Quat qz = quat_from_axis_angle({Vec3::UnitZ(), kHalfPi});
  EXPECT_VECTOR_NEAR(rotate(qz, Vec3::UnitX()), Vec3::UnitY(), 1e-15);
}

TEST(Quaternion, CompositionOrder) {
  // Rot_q(Rot_p(v)) = Rot_{q p}(v): the first rotation stands on the right.
  SplitMix64 rng(4);
  for (int i = 0; i < 200; ++i) {
    const Quat q = normalized(random_quat(rng));
    const Quat p = normalized(random_quat(rng));
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    EXPECT_VECTOR_NEAR(rotate(q, rotate(p, v)), rotate(multiply(q, p), v), 1e-13);
  }
  const Quat qx = quat_from_axis_angle({Vec3::UnitX(), kHalfPi});
  const Quat qz = quat_from_axis_angle({Vec3::UnitZ(), kHalfPi});
  // x axis: qx leaves it, then qz takes it to y. The other order gives y → ... not the same.
  EXPECT_VECTOR_NEAR(rotate(multiply(qz, qx), Vec3::UnitX()), Vec3::UnitY(), 1e-15);
  EXPECT_VECTOR_NEAR(rotate(multiply(qx, qz), Vec3::UnitX()), Vec3::UnitZ(), 1e-15);
}

TEST(Quaternion, ExpLogPow) {
  SplitMix64 rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Quat q = random_quat(rng);
    EXPECT_VECTOR_NEAR(exp(log(q)).coeffs(), q.coeffs(), 1e-12 * norm(q));
    const Quat u = normalized(q);
    EXPECT_VECTOR_NEAR(pow(u, 2.0).coeffs(), multiply(u, u).coeffs(), 1e-12);
    EXPECT_VECTOR_NEAR(multiply(pow(u, 0.5), pow(u, 0.5)).coeffs(), u.coeffs(), 1e-12);
    // pure quaternion with ‖v‖ < π: log(exp(v)) = v.
    const Quat v = pure(Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
    EXPECT_VECTOR_NEAR(log(exp(v)).coeffs(), v.coeffs(), 1e-14);
  }
  // Tiny vector parts keep full relative accuracy.
  const Quat tiny = pure(Vec3(1e-12, -2e-12, 0.5e-12));
  EXPECT_VECTOR_NEAR(log(exp(tiny)).vec(), tiny.vec(), 1e-26);
  EXPECT_VECTOR_NEAR(exp(Quat(0, 0, 0, 0)).coeffs(), Quat::Identity().coeffs(), 0.0);
  // log of a negative real: angle π.
  EXPECT_NEAR(log(Quat(-2, 0, 0, 0)).vec().norm(), kPi, 1e-15);
  EXPECT_NEAR(log(Quat(-2, 0, 0, 0)).w(), std::log(2.0), 1e-15);
}

TEST(Quaternion, CanonicalAndDistance) {
  EXPECT_GT(canonical(Quat(-0.5, 0.5, 0.5, 0.5)).w(), 0.0);
  EXPECT_GT(canonical(Quat(0, 0, -1, 0)).y(), 0.0);
  EXPECT_EQ(canonical(Quat(0, 1, 0, 0)).x(), 1.0);
  const Quat a = quat_from_axis_angle({Vec3(1, 2, 3), 0.3});
  const Quat b = quat_from_axis_angle({Vec3(1, 2, 3), 0.3 + 1e-9});
  EXPECT_NEAR(angular_distance(a, b), 1e-9, 1e-15);
  EXPECT_NEAR(angular_distance(a, Quat(-b.coeffs())), 1e-9, 1e-15);
  EXPECT_NEAR(angular_distance(Quat::Identity(), quat_from_axis_angle({Vec3::UnitY(), kPi})), kPi,
              1e-15);
  EXPECT_TRUE(is_unit(a));
  EXPECT_FALSE(is_unit(Quat(1, 1, 0, 0)));
}

}  // namespace
}  // namespace kinema::math
