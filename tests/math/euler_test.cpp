#include "kinema/math/euler.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/quaternion.hpp"
#include "kinema/math/rotation_matrix.hpp"

namespace kinema::math {
namespace {

EulerConvention conv(const char* name) { return parse_euler_convention(name).value(); }

TEST(EulerConvention, ParsesAll24AndRoundTripsNames) {
  const auto all = EulerConvention::all();
  int proper = 0;
  for (const EulerConvention& c : all) {
    EXPECT_TRUE(c.valid());
    const auto parsed = parse_euler_convention(to_string(c));
    ASSERT_TRUE(parsed) << to_string(c);
    EXPECT_EQ(parsed.value(), c);
    proper += c.is_proper() ? 1 : 0;
  }
  EXPECT_EQ(proper, 12);
  EXPECT_EQ(conv("zyx").frame, EulerFrame::kExtrinsic);
  EXPECT_EQ(conv("ZYX").frame, EulerFrame::kIntrinsic);
}

TEST(EulerConvention, RejectsBadNamesWithReasons) {
  for (const char* bad : {"", "xy", "xyzx", "xxy", "xyy", "xYz", "abc", "x y"}) {
    const auto r = parse_euler_convention(bad);
    ASSERT_FALSE(r) << bad;
    EXPECT_EQ(r.error().code, core::ErrorCode::kParse);
    EXPECT_FALSE(r.error().message.empty());
  }
  EXPECT_NE(parse_euler_convention("xYz").error().message.find("mixes"), std::string::npos);
  EXPECT_NE(parse_euler_convention("xxz").error().message.find("repeats"), std::string::npos);
}

TEST(Euler, ElementaryMeaning) {
  // Fixed xyz: R = Rz(a3) Ry(a2) Rx(a1). Moving XYZ: R = Rx(a1) Ry(a2) Rz(a3).
  const Vec3 a(0.3, -0.7, 1.1);
  const Mat3 rx = matrix_from_rotvec(a[0] * Vec3::UnitX());
  const Mat3 ry = matrix_from_rotvec(a[1] * Vec3::UnitY());
  const Mat3 rz = matrix_from_rotvec(a[2] * Vec3::UnitZ());
  EXPECT_VECTOR_NEAR(matrix_from_euler(a, conv("xyz")), rz * ry * rx, 1e-15);
  EXPECT_VECTOR_NEAR(matrix_from_euler(a, conv("XYZ")), rx * ry * rz, 1e-15);
  // Fixed xyz (a, b, c) is moving ZYX (c, b, a).
  EXPECT_ROTATION_NEAR(quat_from_euler(a, conv("xyz")), quat_from_euler(a.reverse(), conv("ZYX")),
                       1e-15);
  // Eigen's AngleAxis products agree.
  const Quat eigen = Eigen::AngleAxisd(a[0], Vec3::UnitZ()) *
                     Eigen::AngleAxisd(a[1], Vec3::UnitX()) *
                     Eigen::AngleAxisd(a[2], Vec3::UnitZ());
  EXPECT_ROTATION_NEAR(quat_from_euler(a, conv("ZXZ")), eigen, 1e-15);
}

TEST(Euler, RoundTripAll24InRange) {
  SplitMix64 rng(11);
  for (const EulerConvention& c : EulerConvention::all()) {
    for (int i = 0; i < 2000; ++i) {
      const double lo = c.is_proper() ? 0.0 : -kHalfPi;
      // Angles are ill-conditioned near the lock (error ~ ε / distance); stay 1e-2 away here.
      const Vec3 a(rng.uniform(-kPi, kPi), rng.uniform(lo + 1e-2, lo + kPi - 1e-2),
                   rng.uniform(-kPi, kPi));
      const EulerAngles e = euler_from_quat(quat_from_euler(a, c), c);
      EXPECT_FALSE(e.gimbal_lock);
      EXPECT_VECTOR_NEAR(e.angles, a, 1e-12) << to_string(c);
      const EulerAngles m = euler_from_matrix(matrix_from_euler(a, c), c);
      EXPECT_VECTOR_NEAR(m.angles, a, 1e-12) << to_string(c);
    }
  }
}

TEST(Euler, ExtractionRanges) {
  SplitMix64 rng(12);
  for (const EulerConvention& c : EulerConvention::all()) {
    for (int i = 0; i < 2000; ++i) {
      const Quat q = random_rotation(rng);
      const EulerAngles e = euler_from_quat(q, c);
      EXPECT_GE(e.angles[0], -kPi);
      EXPECT_LE(e.angles[0], kPi);
      EXPECT_GE(e.angles[2], -kPi);
      EXPECT_LE(e.angles[2], kPi);
      if (c.is_proper()) {
        EXPECT_GE(e.angles[1], 0.0);
        EXPECT_LE(e.angles[1], kPi);
      } else {
        EXPECT_GE(e.angles[1], -kHalfPi);
        EXPECT_LE(e.angles[1], kHalfPi);
      }
      EXPECT_ROTATION_NEAR(quat_from_euler(e.angles, c), q, 1e-14) << to_string(c);
    }
  }
}

TEST(Euler, GimbalLockSetsTheThirdAngleToZeroAndFlagsIt) {
  SplitMix64 rng(13);
  for (const EulerConvention& c : EulerConvention::all()) {
    const std::array<double, 2> singular =
        c.is_proper() ? std::array<double, 2>{0.0, kPi} : std::array<double, 2>{-kHalfPi, kHalfPi};
    for (double middle : singular) {
      for (double offset : {0.0, 1e-9, -1e-9, 5e-8}) {
        const Vec3 a(rng.uniform(-3, 3), middle + offset, rng.uniform(-3, 3));
        const Quat q = quat_from_euler(a, c);
        const EulerAngles e = euler_from_quat(q, c);
        EXPECT_TRUE(e.gimbal_lock) << to_string(c) << " middle " << middle + offset;
        EXPECT_EQ(e.angles[2], 0.0) << to_string(c);
        // The rotation is reproduced to the size of the neglected offset.
        EXPECT_LE(angular_distance(quat_from_euler(e.angles, c), q), 2.0 * std::abs(offset) + 1e-14)
            << to_string(c);
      }
      // Just outside the tolerance: not locked, and exact.
      const Vec3 a(0.4, middle + (middle > 0 || !c.is_proper() ? -1e-6 : 1e-6), -0.9);
      const EulerAngles e = euler_from_quat(quat_from_euler(a, c), c);
      EXPECT_FALSE(e.gimbal_lock) << to_string(c);
      EXPECT_ROTATION_NEAR(quat_from_euler(e.angles, c), quat_from_euler(a, c), 1e-15);
    }
  }
}

TEST(Euler, GimbalLockLosesADegreeOfFreedom) {
  // At b = 90° (xyz), (a, 90°, c) and (a + s, 90°, c + s) are the same rotation: only a − c counts.
  const EulerConvention c = conv("xyz");
  for (double s : {0.1, 0.5, 2.0}) {
    EXPECT_ROTATION_NEAR(quat_from_euler(Vec3(0.3, kHalfPi, 0.2), c),
                         quat_from_euler(Vec3(0.3 + s, kHalfPi, 0.2 + s), c), 1e-15);
  }
  // Away from the lock, the same change is a different rotation.
  EXPECT_GT(angular_distance(quat_from_euler(Vec3(0.3, 1.0, 0.2), c),
                             quat_from_euler(Vec3(0.8, 1.0, 0.7), c)),
            0.1);
}

TEST(Euler, ClosestEulerIsContinuousAcrossWrapAndBranches) {
  SplitMix64 rng(14);
  for (const EulerConvention& c : EulerConvention::all()) {
    // A smooth tumbling motion sampled densely.
    const Vec3 axis = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    Vec3 previous = euler_from_quat(Quat::Identity(), c).angles;
    for (int i = 1; i <= 2000; ++i) {
      const double t = i * 0.005;
      const Quat q =
          quat_from_rotvec(3.0 * t * axis) * quat_from_rotvec(Vec3(0.2 * std::sin(t), 0, 0));
      const EulerAngles e = euler_from_quat_continuous(q, c, previous);
      EXPECT_ROTATION_NEAR(quat_from_euler(e.angles, c), q, 1e-12) << to_string(c);
      // Away from the singularity the Euler rates are bounded: no 2π wraps, no branch flips.
      const double offset = c.is_proper() ? 0.0 : kHalfPi;
      if (std::abs(std::remainder(e.angles[1] - offset, kPi)) > 0.3) {
        EXPECT_LT((e.angles - previous).cwiseAbs().maxCoeff(), 0.2)
            << to_string(c) << " step " << i;
      }
      previous = e.angles;
    }
  }
}

TEST(Euler, ClosestEulerPicksTheNearRepresentative) {
  const EulerConvention c = conv("ZYX");
  const Vec3 previous(3.1, 0.2, -3.1);
  const Vec3 angles(-3.1, 0.2, 3.1);  // same rotation, wrapped
  EXPECT_VECTOR_NEAR(closest_euler(angles, c, previous), Vec3(kTwoPi - 3.1, 0.2, -kTwoPi + 3.1),
                     1e-12);
  // The other branch: (a + π, π − b, c + π).
  const Vec3 other(0.5 + kPi, kPi - 0.3, 0.7 + kPi);
  EXPECT_VECTOR_NEAR(closest_euler(other, c, Vec3(0.5, 0.3, 0.7)), Vec3(0.5, 0.3, 0.7), 1e-12);
  // Gimbal lock: the free pair is shared to stay near the previous angles.
  const Vec3 locked(0.9, kHalfPi, 0.0);
  const Vec3 near = closest_euler(locked, c, Vec3(0.5, kHalfPi, -0.4));
  EXPECT_ROTATION_NEAR(quat_from_euler(near, c), quat_from_euler(locked, c), 1e-12);
  EXPECT_LT((near - Vec3(0.5, kHalfPi, -0.4)).norm(), 1e-9);
}

}  // namespace
}  // namespace kinema::math
