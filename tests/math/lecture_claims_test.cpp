// The lecture's claims about orientation, checked numerically (examples/ shows them as programs).
#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/euler.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {
namespace {

TEST(LectureClaims, LinearInterpolationOfMatricesLosesOrthonormality) {
  const Mat3 a = Mat3::Identity();
  const Mat3 b = matrix_from_quat(quat_from_axis_angle({Vec3::UnitZ(), radians(120)}));
  const Mat3 half = 0.5 * (a + b);
  EXPECT_FALSE(is_rotation_matrix(half, 1e-3));
  EXPECT_NEAR(half.determinant(), 0.25,
              1e-14);  // cos²(60°): the object shrinks to a quarter volume
  // Slerp's halfway point is a rotation.
  EXPECT_TRUE(is_rotation_matrix(
      matrix_from_quat(slerp(quat_from_matrix(a), quat_from_matrix(b), 0.5)), 1e-14));
  // At 180° the element-wise halfway matrix is singular.
  const Mat3 c = matrix_from_quat(quat_from_axis_angle({Vec3::UnitZ(), kPi}));
  EXPECT_NEAR((0.5 * (a + c)).determinant(), 0.0, 1e-15);
}

TEST(LectureClaims, EulerInterpolationLeavesTheGreatCircle) {
  const Quat q0 = Quat::Identity();
  const Quat q1 = quat_from_axis_angle({Vec3(1, 1, 1), radians(90)});
  const Vec3 axis = Vec3(1, 1, 1).normalized();
  const EulerConvention c = parse_euler_convention("xyz").value();
  const Vec3 e0 = euler_from_quat(q0, c).angles;
  const Vec3 e1 = euler_from_quat(q1, c).angles;
  double worst_euler = 0.0, worst_slerp = 0.0;
  for (int i = 1; i < 20; ++i) {
    const double t = i / 20.0;
    const AxisAngle ae = axis_angle_from_quat(quat_from_euler((1 - t) * e0 + t * e1, c));
    const AxisAngle as = axis_angle_from_quat(slerp(q0, q1, t));
    worst_euler = std::max(worst_euler, std::acos(std::min(1.0, ae.axis.dot(axis))));
    worst_slerp = std::max(worst_slerp, std::acos(std::min(1.0, as.axis.dot(axis))));
  }
  EXPECT_GT(worst_euler, radians(2.0));  // swings out of the plane of rotation
  EXPECT_LT(worst_slerp, 1e-7);          // stays on the great circle
}

TEST(LectureClaims, GimbalLockLosesADegreeOfFreedom) {
  // The Jacobian of R(a1, a2, a3) with respect to the angles has rank 2 at a2 = 90° (xyz) and 3
  // elsewhere: measure the smallest singular value of the angular-velocity map.
  const EulerConvention c = parse_euler_convention("xyz").value();
  auto smallest_singular_value = [&](const Vec3& a) {
    Mat3 j = Mat3::Zero();
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Vec3 d = Vec3::Zero();
      d[k] = h;
      j.col(k) =
          angular_velocity_world(quat_from_euler(a - d, c), quat_from_euler(a + d, c), 2 * h);
    }
    const Eigen::JacobiSVD<Mat3> svd(j);
    const Vec3 sv = svd.singularValues();
    return sv.minCoeff();
  };
  EXPECT_LT(smallest_singular_value(Vec3(0.3, kHalfPi, -0.4)), 1e-8);
  EXPECT_GT(smallest_singular_value(Vec3(0.3, 0.5, -0.4)), 0.1);
}

}  // namespace
}  // namespace kinema::math
