// The automatic reprojection threshold: factor × a quantile of the residuals against closed forms
// (a small sample by hand, the Rayleigh distribution of isotropic Gaussian pixel noise, with up to
// 70 % outliers), its floor, and its options' refusals.
#include "kinema/mocap/triangulate/robust_threshold.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace kinema::mocap {
namespace {

TEST(RobustThreshold, IsAMultipleOfTheFirstQuartileAndIgnoresTheOutliersSize) {
  // Sorted {1, 2, 3, 4, 100}: the first quartile (index ⌊0.25 · 4⌋ = 1) is 2.
  const std::vector<double> r = {4.0, 1.0, 100.0, 3.0, 2.0};
  EXPECT_NEAR(robust_threshold_px(r), 4.1818 * 2.0, 1e-12);
  EXPECT_NEAR(robust_threshold_px(r, {.quantile = 0.5, .factor = 2.0}), 6.0, 1e-12);
  // The outlier's size does not matter, an infinite residual (behind a camera) included.
  const std::vector<double> far = {4.0, 1.0, std::numeric_limits<double>::infinity(), 3.0, 2.0};
  EXPECT_EQ(robust_threshold_px(far), robust_threshold_px(r));
  EXPECT_EQ(median_of(std::vector<double>{4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(median_of(std::vector<double>{}), 0.0);
}

TEST(RobustThreshold, KeepsAllButTheRayleighTailOfGaussianNoise) {
  // Errors of isotropic Gaussian noise σ: Rayleigh, first quartile σ √(−2 ln 0.75) = 0.758528 σ,
  // so the threshold is 4.1818 · 0.758528 σ = 3.17201 σ and exp(−3.17201² / 2) = 0.653 % lie
  // above it.
  const double sigma = 0.7;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, sigma);
  std::vector<double> r(200'000);
  for (double& e : r) {
    const double dx = n(rng);
    const double dy = n(rng);
    e = std::hypot(dx, dy);
  }
  const double t = robust_threshold_px(r, {.min_threshold_px = 1e-3});
  EXPECT_NEAR(t / sigma, 3.17201, 0.02);
  std::size_t above = 0;
  for (const double e : r) above += e > t ? 1 : 0;
  EXPECT_NEAR(static_cast<double>(above) / static_cast<double>(r.size()), 0.00653, 0.001);
  // With a third, then 70 %, of gross outliers (a bad camera, keypoints that disagree) the bound
  // moves (to the inliers' 37.5 % and 83.3 % points: 4.055 σ and 7.91 σ) but stays far below them.
  std::vector<double> third = r;
  for (std::size_t i = 0; i < third.size(); i += 3) third[i] = 80.0 + third[i];
  EXPECT_NEAR(robust_threshold_px(third) / sigma, 4.1818 * std::sqrt(-2.0 * std::log(0.625)), 0.03);
  std::vector<double> most = r;
  for (std::size_t i = 0; i < most.size(); ++i)
    if (i % 10 < 7) most[i] = 80.0 + most[i];
  const double contaminated = robust_threshold_px(most);
  EXPECT_NEAR(contaminated / sigma, 4.1818 * std::sqrt(-2.0 * std::log(1.0 / 6.0)), 0.08);
  EXPECT_LT(contaminated, 10.0);
}

TEST(RobustThreshold, NeverGoesBelowItsFloorAndIsInfiniteWithoutResiduals) {
  const std::vector<double> exact(50, 1e-9);
  EXPECT_EQ(robust_threshold_px(exact), 1.0);
  EXPECT_EQ(robust_threshold_px(exact, {.min_threshold_px = 0.25}), 0.25);
  EXPECT_TRUE(std::isinf(robust_threshold_px(std::vector<double>{})));
  const std::vector<double> hidden(3, std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isinf(robust_threshold_px(hidden)));
}

TEST(RobustThreshold, OptionsRefuseOutOfRangeFields) {
  EXPECT_TRUE(AutomaticThresholdOptions{}.validate());
  const std::vector<std::pair<AutomaticThresholdOptions, const char*>> bad = {
      {{.quantile = 0.0}, "quantile"},
      {{.quantile = 1.0}, "quantile"},
      {{.factor = 0.0}, "factor"},
      {{.factor = std::numeric_limits<double>::infinity()}, "factor"},
      {{.min_threshold_px = 0.0}, "min_threshold_px"},
      {{.min_threshold_px = std::nan("")}, "min_threshold_px"},
      {{.max_passes = 0}, "max_passes"},
      {{.max_sample_points = 0}, "max_sample_points"},
  };
  for (const auto& [options, field] : bad) {
    const auto r = options.validate();
    ASSERT_FALSE(r) << field;
    EXPECT_NE(r.error().message.find(field), std::string::npos) << r.error().message;
  }
}

}  // namespace
}  // namespace kinema::mocap
