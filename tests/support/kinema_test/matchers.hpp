#pragma once
// Test helpers shared by the suites: rotation/vector comparison macros and a seeded generator.

#include <gtest/gtest.h>

#include <string>

#include "kinema/math/quaternion.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/math/types.hpp"

namespace kinema::test {

inline ::testing::AssertionResult rotation_near(const char* a_expr, const char* b_expr, const char*,
                                                const math::Quat& a, const math::Quat& b,
                                                double tolerance) {
  const double d = math::max_abs_difference_up_to_sign(a, b);
  if (d <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a_expr << " = [" << a.w() << ", " << a.x() << ", " << a.y() << ", " << a.z() << "] and "
         << b_expr << " = [" << b.w() << ", " << b.x() << ", " << b.y() << ", " << b.z()
         << "] differ by " << d << " (up to sign) > " << tolerance;
}

template <class A, class B>
::testing::AssertionResult vector_near(const char* a_expr, const char* b_expr, const char*,
                                       const A& a, const B& b, double tolerance) {
  const double d = (a - b).cwiseAbs().maxCoeff();
  if (d <= tolerance) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a_expr << " = [" << a.transpose() << "] and " << b_expr << " = [" << b.transpose()
         << "] differ by " << d << " > " << tolerance;
}

}  // namespace kinema::test

/// Quaternions equal up to sign, component-wise within tol.
#define EXPECT_ROTATION_NEAR(a, b, tol) \
  EXPECT_PRED_FORMAT3(::kinema::test::rotation_near, a, b, tol)
/// Eigen vectors/matrices equal component-wise within tol.
#define EXPECT_VECTOR_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::kinema::test::vector_near, a, b, tol)
