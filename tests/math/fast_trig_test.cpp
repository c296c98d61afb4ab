// The polynomial kernels behind slerp, measured against libm (long double) on dense grids.
#include "fast_trig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace kinema::math::detail {
namespace {

template <int kTerms>
double sincos_error() {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double x = (std::numbers::pi / 2) * i / 200000.0;
    const SinCos sc = sincos_half_pi<kTerms>(x);
    worst = std::max(worst, std::abs(sc.sin - static_cast<double>(std::sin(static_cast<long double>(x)))));
    worst = std::max(worst, std::abs(sc.cos - static_cast<double>(std::cos(static_cast<long double>(x)))));
  }
  return worst;
}

template <int kTerms>
double atan2_error() {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = (std::numbers::pi / 2) * i / 200000.0;
    const double y = std::sin(a), x = std::cos(a);
    const long double ref = std::atan2(static_cast<long double>(y), static_cast<long double>(x));
    worst = std::max(worst, std::abs(atan2_first_quadrant<kTerms>(y, x) - static_cast<double>(ref)));
    // Unnormalised arguments too.
    worst = std::max(worst, std::abs(atan2_first_quadrant<kTerms>(3.0 * y, 3.0 * x) - static_cast<double>(ref)));
  }
  return worst;
}

TEST(FastTrig, AccurateKernels) {
  EXPECT_LE(sincos_error<9>(), 4e-16);
  EXPECT_LE(atan2_error<12>(), 5e-16);
}

TEST(FastTrig, FastKernels) {
  EXPECT_LE(sincos_error<6>(), 2e-10);
  EXPECT_LE(atan2_error<6>(), 2e-9);
  EXPECT_GT(sincos_error<6>(), 1e-14);  // really the cheaper polynomial
}

TEST(FastTrig, Endpoints) {
  EXPECT_EQ(atan2_first_quadrant<12>(0.0, 1.0), 0.0);
  EXPECT_NEAR(atan2_first_quadrant<12>(1.0, 0.0), std::numbers::pi / 2, 1e-16);
  EXPECT_NEAR(sincos_half_pi<9>(0.0).sin, 0.0, 1e-16);
  EXPECT_NEAR(sincos_half_pi<9>(0.0).cos, 1.0, 1e-16);
}

}  // namespace
}  // namespace kinema::math::detail
