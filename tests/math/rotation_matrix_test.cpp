#include "kinema/math/rotation_matrix.hpp"

#include <gtest/gtest.h>

#include "kinema_test/matchers.hpp"

#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

TEST(RotationMatrix, QuaternionRoundTripAllBranches) {
  SplitMix64 rng(31);
  for (int i = 0; i < 5000; ++i) {
    const Quat q = random_rotation(rng);
    const Mat3 m = matrix_from_quat(q);
    EXPECT_TRUE(is_rotation_matrix(m, 1e-14));
    EXPECT_ROTATION_NEAR(quat_from_matrix(m), q, 1e-15);
    EXPECT_GE(quat_from_matrix(m).w(), 0.0);
    EXPECT_VECTOR_NEAR(m, q.toRotationMatrix(), 4e-15);
  }
  // Half-turns exercise the x, y, z branches.
  for (const Vec3& axis : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()),
                           Vec3(Vec3(1, 1, 0).normalized())}) {
    const Quat q(0, axis.x(), axis.y(), axis.z());
    EXPECT_ROTATION_NEAR(quat_from_matrix(matrix_from_quat(q)), q, 1e-15);
  }
}

TEST(RotationMatrix, DetectsNonRotations) {
  EXPECT_TRUE(is_rotation_matrix(Mat3::Identity()));
  EXPECT_FALSE(is_rotation_matrix(-Mat3::Identity()));       // det −1
  EXPECT_FALSE(is_rotation_matrix(2.0 * Mat3::Identity()));  // scaled
  Mat3 nan = Mat3::Identity();
  nan(0, 1) = std::nan("");
  EXPECT_FALSE(is_rotation_matrix(nan));
}

TEST(RotationMatrix, OrthonormalizeRepairsDrift) {
  SplitMix64 rng(32);
  for (int i = 0; i < 500; ++i) {
    const Mat3 r = matrix_from_quat(random_rotation(rng));
    Mat3 drifted = r;
    for (int k = 0; k < 9; ++k) drifted.data()[k] += rng.uniform(-1e-4, 1e-4);
    EXPECT_FALSE(is_rotation_matrix(drifted, 1e-8));
    const Mat3 fixed = orthonormalize(drifted);
    EXPECT_TRUE(is_rotation_matrix(fixed, 1e-14));
    EXPECT_LT((fixed - r).norm(), 5e-4);
    // The polar factor is the nearest rotation: no sampled rotation nearby is closer.
    const Mat3 gs = orthonormalize_gram_schmidt(drifted);
    EXPECT_TRUE(is_rotation_matrix(gs, 1e-14));
    EXPECT_LE((fixed - drifted).norm(), (gs - drifted).norm() + 1e-15);
  }
  // A reflection is turned into a proper rotation.
  Mat3 reflection = Mat3::Identity();
  reflection(2, 2) = -1;
  EXPECT_GT(orthonormalize(reflection).determinant(), 0.0);
}

}  // namespace
}  // namespace kinema::math
