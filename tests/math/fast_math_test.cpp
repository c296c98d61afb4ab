// The polynomial kernels behind slerp and the Euler conversions, against long double libm.
#include "kinema/math/detail/fast_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "kinema/math/random_rotation.hpp"

namespace kinema::math::detail {
namespace {

using L = long double;

template <int kTerms>
double atan_error() {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double z = i / 200000.0;
    const double ref = static_cast<double>(std::atan(static_cast<L>(z)));
    worst = std::max(worst, std::abs(atan_ratio<kTerms>(z, 1.0) - ref));
    worst = std::max(worst, std::abs(atan_ratio<kTerms>(3.0 * z, 3.0) - ref));
  }
  return worst;
}

TEST(FastMath, AtanKernel) {
  EXPECT_LE(atan_error<7>(), 2.5e-16);
  EXPECT_LE(atan_error<4>(), 2e-10);
  EXPECT_GT(atan_error<4>(), 1e-14);  // the term count matters: the test can tell
}

TEST(FastMath, QuarterTurnTableAndKernels) {
  double worst_table = 0.0, worst_sincos = 0.0, worst_angle = 0.0, worst_scaled = 0.0;
  for (int k = 0; k <= 64; ++k) {
    const L x = std::numbers::pi_v<L> * k / 128;
    worst_table =
        std::max(worst_table, std::abs(kQuarterTurn.sin[k] - static_cast<double>(std::sin(x))));
    worst_table =
        std::max(worst_table, std::abs(kQuarterTurn.cos[k] - static_cast<double>(std::cos(x))));
  }
  SplitMix64 rng(83);
  for (int i = 0; i <= 200000; ++i) {
    const double x = (std::numbers::pi / 2) * i / 200000.0;
    const SinCos sc = sincos_quarter_turn(x);
    worst_sincos =
        std::max(worst_sincos, std::abs(sc.sin - static_cast<double>(std::sin(static_cast<L>(x)))));
    worst_sincos =
        std::max(worst_sincos, std::abs(sc.cos - static_cast<double>(std::cos(static_cast<L>(x)))));
    // The angle of (cos x, sin x), split, and sin/cos of t times it.
    const double s = std::sin(x), d = std::cos(x);
    const L theta = std::atan2(static_cast<L>(s), static_cast<L>(d));
    const SplitAngle a = split_angle_of_unit(s, d, s * s);
    const L ours = static_cast<L>(a.k) * std::numbers::pi_v<L> / 128 + a.delta;
    worst_angle = std::max(worst_angle, static_cast<double>(std::abs(ours - theta)));
    const double t = rng.uniform();
    const SinCos st = sincos_of_scaled_angle(t, a);
    worst_scaled =
        std::max(worst_scaled, std::abs(st.sin - static_cast<double>(std::sin(t * theta))));
    worst_scaled =
        std::max(worst_scaled, std::abs(st.cos - static_cast<double>(std::cos(t * theta))));
  }
  EXPECT_LE(worst_table, 2.3e-16);
  EXPECT_LE(worst_sincos, 4.5e-16);
  EXPECT_LE(worst_angle, 3e-16);
  EXPECT_LE(worst_scaled, 4.5e-16);
}

TEST(FastMath, SincosAnyArgument) {
  SplitMix64 rng(81);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = i < 100000 ? rng.uniform(-10, 10) : rng.uniform(-1e5, 1e5);
    const SinCos sc = sincos(x);
    worst = std::max(worst, std::abs(sc.sin - static_cast<double>(std::sin(static_cast<L>(x)))));
    worst = std::max(worst, std::abs(sc.cos - static_cast<double>(std::cos(static_cast<L>(x)))));
  }
  EXPECT_LE(worst, 4.5e-16);
  // Exact values where rotations need them, quadrant boundaries, and the libm fallback.
  EXPECT_EQ(sincos(0.0).sin, 0.0);
  EXPECT_EQ(sincos(0.0).cos, 1.0);
  EXPECT_NEAR(sincos(std::numbers::pi / 2).cos, 0.0, 1e-16);
  EXPECT_NEAR(sincos(-std::numbers::pi).sin, 0.0, 2e-16);
  EXPECT_DOUBLE_EQ(sincos(1e7).sin, std::sin(1e7));
  EXPECT_TRUE(std::isnan(sincos(std::numeric_limits<double>::quiet_NaN()).sin));
  EXPECT_TRUE(std::isnan(sincos(std::numeric_limits<double>::infinity()).cos));
}

TEST(FastMath, Atan2AllQuadrantsAndSpecialValues) {
  SplitMix64 rng(82);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double y = rng.uniform(-2, 2) * (i % 3 == 0 ? 1e-8 : 1.0);
    const double x = rng.uniform(-2, 2);
    worst = std::max(worst, std::abs(atan2(y, x) - static_cast<double>(std::atan2(
                                                       static_cast<L>(y), static_cast<L>(x)))));
  }
  EXPECT_LE(worst, 4.5e-16);
  for (double y : {0.0, -0.0, 1.0, -1.0}) {
    for (double x : {0.0, -0.0, 1.0, -1.0, std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
      const double ours = atan2(y, x), ref = std::atan2(y, x);
      EXPECT_NEAR(ours, ref, 2e-16) << y << ", " << x;
      EXPECT_EQ(std::signbit(ours), std::signbit(ref)) << y << ", " << x;
    }
  }
  EXPECT_TRUE(std::isnan(atan2(std::nan(""), 1.0)));
  EXPECT_NEAR(atan2(1e300, 1e-300), std::numbers::pi / 2, 2e-16);
}

}  // namespace
}  // namespace kinema::math::detail
