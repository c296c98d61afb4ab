#include "kinema/math/axis_angle.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {
namespace {

TEST(AxisAngle, RoundTripAndKnownValues) {
  const Quat q = quat_from_axis_angle({Vec3(0, 0, 2), kHalfPi});  // axis normalised
  EXPECT_ROTATION_NEAR(q, Quat(std::sqrt(0.5), 0, 0, std::sqrt(0.5)), 2.3e-16);
  SplitMix64 rng(21);
  for (int i = 0; i < 2000; ++i) {
    const Quat r = random_rotation(rng);
    const AxisAngle aa = axis_angle_from_quat(r);
    EXPECT_GE(aa.angle, 0.0);
    EXPECT_LE(aa.angle, kPi);
    EXPECT_NEAR(aa.axis.norm(), 1.0, 1e-15);
    EXPECT_ROTATION_NEAR(quat_from_axis_angle(aa), r, 1e-15);
  }
  EXPECT_EQ(axis_angle_from_quat(Quat::Identity()).angle, 0.0);
  EXPECT_ROTATION_NEAR(quat_from_axis_angle({Vec3::Zero(), 1.0}), Quat::Identity(), 0.0);
}

TEST(Rotvec, AccurateNearZero) {
  for (double theta : {1e-300, 1e-20, 1e-10, 1e-6, 1e-5, 9e-5, 1.1e-4, 1e-3}) {
    const Vec3 r = theta * Vec3(0.6, -0.8, 0.0);
    const Quat q = quat_from_rotvec(r);
    // Reference: sin(θ/2)/θ for tiny θ is ½ to relative 1e-16; use long double for larger θ.
    const long double half = static_cast<long double>(theta) / 2;
    const long double k = std::sin(half) / static_cast<long double>(theta);
    EXPECT_NEAR(q.x() / r.x(), static_cast<double>(k), 1e-16) << theta;
    EXPECT_NEAR(q.w(), static_cast<double>(std::cos(half)), 1e-16);
    const Vec3 back = rotvec_from_quat(q);
    EXPECT_NEAR((back - r).norm() / theta, 0.0, 1e-15) << theta;
  }
}

TEST(Rotvec, AccurateNearPi) {
  for (double eps : {0.0, 1e-15, 1e-12, 1e-9, 1e-6}) {
    const Vec3 axis = Vec3(1, 2, -2).normalized();
    const Vec3 r = (kPi - eps) * axis;
    const Vec3 back = rotvec_from_quat(quat_from_rotvec(r));
    // At exactly π the opposite rotation vector is equally valid.
    const double d = std::min((back - r).norm(), (back + r).norm());
    EXPECT_LT(d, 1e-14) << eps;
    EXPECT_LE(back.norm(), kPi + 1e-15);
  }
}

TEST(Rotvec, MatrixMatchesQuaternion) {
  SplitMix64 rng(22);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 r(rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3));
    EXPECT_VECTOR_NEAR(matrix_from_rotvec(r), matrix_from_quat(quat_from_rotvec(r)), 1e-14);
  }
  const Vec3 small(1e-7, 2e-7, -1e-7);
  EXPECT_VECTOR_NEAR(matrix_from_rotvec(small), matrix_from_quat(quat_from_rotvec(small)), 1e-16);
  EXPECT_VECTOR_NEAR(skew(Vec3(1, 2, 3)) * Vec3(4, 5, 6), Vec3(1, 2, 3).cross(Vec3(4, 5, 6)), 0.0);
}

}  // namespace
}  // namespace kinema::math
