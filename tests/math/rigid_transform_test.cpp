#include "kinema/math/rigid_transform.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/dual_quaternion.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

RigidTransform random_transform(SplitMix64& rng) {
  return {random_rotation(rng), Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2))};
}

TEST(RigidTransform, ComposeInverseApplyMatchMatrices) {
  SplitMix64 rng(61);
  for (int i = 0; i < 1000; ++i) {
    const RigidTransform b_from_a = random_transform(rng);
    const RigidTransform c_from_b = random_transform(rng);
    const Vec3 p_in_a(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const RigidTransform c_from_a = c_from_b * b_from_a;
    EXPECT_VECTOR_NEAR(c_from_a.apply(p_in_a), c_from_b.apply(b_from_a.apply(p_in_a)), 1e-14);
    EXPECT_VECTOR_NEAR(c_from_a.matrix(), c_from_b.matrix() * b_from_a.matrix(), 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.inverse().apply(b_from_a.apply(p_in_a)), p_in_a, 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.inverse().matrix(), b_from_a.matrix().inverse(), 1e-13);
    const RigidTransform round = RigidTransform::from_matrix(b_from_a.matrix());
    EXPECT_ROTATION_NEAR(round.rotation, b_from_a.rotation, 1e-15);
    EXPECT_VECTOR_NEAR(b_from_a.isometry() * p_in_a, b_from_a.apply(p_in_a), 1e-14);
    EXPECT_VECTOR_NEAR(b_from_a.apply_vector(p_in_a), rotate(b_from_a.rotation, p_in_a), 1e-15);
  }
}

TEST(RigidTransform, InterpolationEndpoints) {
  SplitMix64 rng(62);
  for (int i = 0; i < 200; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    for (auto f : {&interpolate, &interpolate_screw}) {
      EXPECT_LT(rotation_distance(f(a, b, 0.0), a), 1e-12);
      EXPECT_LT(translation_distance(f(a, b, 0.0), a), 1e-12);
      EXPECT_LT(rotation_distance(f(a, b, 1.0), b), 1e-12);
      EXPECT_LT(translation_distance(f(a, b, 1.0), b), 1e-12);
    }
  }
}

TEST(RigidTransform, ScrewInterpolationIsAUniformScrewMotion) {
  // a⁻¹ · screw(t) is the t-th power of a⁻¹ b: halves compose to the whole.
  SplitMix64 rng(63);
  for (int i = 0; i < 200; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    const RigidTransform half = a.inverse() * interpolate_screw(a, b, 0.5);
    const RigidTransform whole = half * half;
    const RigidTransform expected = a.inverse() * b;
    EXPECT_LT(rotation_distance(whole, expected), 1e-12);
    EXPECT_LT(translation_distance(whole, expected), 1e-11);
  }
  // A pure rotation about an offset axis: the screw keeps points on circles, lerp does not.
  const RigidTransform a{};
  const Vec3 centre(1, 0, 0);
  const Quat r = quat_from_axis_angle({Vec3::UnitZ(), kPi / 2});
  const RigidTransform b{r, centre - rotate(r, centre)};
  const Vec3 p = interpolate_screw(a, b, 0.5).apply(Vec3::Zero());
  EXPECT_NEAR((p - centre).norm(), 1.0, 1e-14);
  EXPECT_LT((interpolate(a, b, 0.5).apply(Vec3::Zero()) - centre).norm(), 0.99);
}

TEST(DualQuaternion, RoundTripProductAndBlend) {
  SplitMix64 rng(64);
  for (int i = 0; i < 500; ++i) {
    const RigidTransform a = random_transform(rng);
    const RigidTransform b = random_transform(rng);
    const DualQuat da = DualQuat::from_transform(a);
    const RigidTransform back = da.to_transform();
    EXPECT_LT(rotation_distance(back, a), 1e-14);
    EXPECT_LT(translation_distance(back, a), 1e-14);
    const RigidTransform ab = (da * DualQuat::from_transform(b)).to_transform();
    EXPECT_LT(rotation_distance(ab, a * b), 1e-13);
    EXPECT_LT(translation_distance(ab, a * b), 1e-13);
    const RigidTransform identity = (da * da.conjugate()).to_transform();
    EXPECT_LT(translation_distance(identity, RigidTransform{}), 1e-13);
    // Blending one transform with itself (any weights) returns it.
    const std::vector<RigidTransform> same{a, a};
    const RigidTransform blended = blend_dual_quaternions(same, std::vector<double>{0.3, 0.7});
    EXPECT_LT(translation_distance(blended, a), 1e-13);
  }
}

}  // namespace
}  // namespace kinema::math
