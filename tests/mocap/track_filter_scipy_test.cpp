// kinema's Butterworth design, filtfilt and GCV smoothing spline against scipy
// (tests/oracle/scipy_filter.py writes the reference; ctest runs it first as a fixture). Run:
// kinema_mocap_track_scipy_tests ORACLE_DIR.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"

#include "kinema/mocap/track/filter.hpp"

namespace kinema::mocap {
namespace {

class ScipyFilterOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string file = test::oracle_dir() + "/scipy_filter.json";
    if (test::oracle_dir().empty() || !std::filesystem::exists(file)) {
      GTEST_SKIP() << "scipy filter reference not found (needs python3-scipy >= 1.10; run "
                      "through ctest)";
    }
    std::ifstream in(file);
    reference_ = nlohmann::json::parse(in);
  }
  nlohmann::json reference_;
};

std::vector<double> vec(const nlohmann::json& j) { return j.get<std::vector<double>>(); }

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST_F(ScipyFilterOracle, ButterworthCoefficientsAndFiltfiltMatchScipy) {
  std::size_t cases = 0;
  std::size_t rejected = 0;
  double worst_coefficient = 0.0;
  double worst_value = 0.0;
  for (const auto& c : reference_["butterworth"]) {
    const int order = c["order"].get<int>();
    const double cutoff = c["cutoff"].get<double>();
    const double rate = c["rate"].get<double>();
    const auto filter = butterworth_lowpass(order, cutoff, rate);
    ASSERT_TRUE(filter) << filter.error().message;
    const std::vector<double> b = vec(c["b"]);
    const std::vector<double> a = vec(c["a"]);
    ASSERT_EQ(filter->b.size(), b.size());
    ASSERT_EQ(filter->a.size(), a.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
      // Relative to the largest coefficient of each polynomial.
      worst_coefficient = std::max(worst_coefficient, std::abs(filter->b[i] - b[i]) / max_abs(b));
      worst_coefficient = std::max(worst_coefficient, std::abs(filter->a[i] - a[i]) / max_abs(a));
    }
    const std::vector<double> x = vec(c["x"]);
    const auto y = filtfilt(*filter, x);
    if (c.contains("rejected")) {
      // scipy raises for a signal of padlen samples; so does kinema.
      EXPECT_FALSE(y) << "order " << order << ", " << x.size() << " samples";
      ++rejected;
      continue;
    }
    ASSERT_TRUE(y) << y.error().message;
    const std::vector<double> expected = vec(c["y"]);
    ASSERT_EQ(y->size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const double error = std::abs((*y)[i] - expected[i]) / std::max(1.0, std::abs(expected[i]));
      worst_value = std::max(worst_value, error);
      ASSERT_LE(error, 1e-9) << "order " << order << ", fc " << cutoff << " Hz at " << rate
                             << " Hz, " << x.size() << " samples, sample " << i;
    }
    ++cases;
  }
  EXPECT_GE(cases, 50U);
  EXPECT_GE(rejected, 10U);
  EXPECT_LE(worst_coefficient, 1e-12);
  std::printf("filtfilt vs scipy %s: %zu signals, worst relative error %.2e (coefficients %.2e)\n",
              reference_["scipy"].get<std::string>().c_str(), cases, worst_value,
              worst_coefficient);
}

TEST_F(ScipyFilterOracle, SmoothingSplineWithGivenLambdaMatchesMakeSmoothingSpline) {
  double worst = 0.0;
  for (const auto& c : reference_["spline"]) {
    const std::vector<double> x = vec(c["x"]);
    const std::vector<double> y = vec(c["y"]);
    const double lam = c["lam"].get<double>();
    const auto s = smoothing_spline(x, y, {}, lam);
    ASSERT_TRUE(s) << s.error().message;
    const std::vector<double> expected = vec(c["values"]);
    for (std::size_t i = 0; i < expected.size(); ++i) {
      worst = std::max(worst, std::abs(s->values[i] - expected[i]));
      ASSERT_NEAR(s->values[i], expected[i], 1e-9) << x.size() << " samples, lam " << lam;
    }
  }
  std::printf("smoothing spline vs make_smoothing_spline: worst difference %.2e\n", worst);
}

TEST_F(ScipyFilterOracle, GcvChoosesScipysLambda) {
  ASSERT_GE(reference_["gcv"].size(), 2U);
  for (const auto& c : reference_["gcv"]) {
    const std::vector<double> x = vec(c["x"]);
    const std::vector<double> y = vec(c["y"]);
    const auto s = smoothing_spline(x, y);
    ASSERT_TRUE(s) << s.error().message;
    // scipy's λ is known to a 2 % grid step; the fits agree far closer than the noise.
    EXPECT_NEAR(std::log(s->lambda), std::log(c["lam"].get<double>()), 0.03) << x.size();
    const std::vector<double> expected = vec(c["values"]);
    double worst = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i)
      worst = std::max(worst, std::abs(s->values[i] - expected[i]));
    EXPECT_LE(worst, 1e-5) << x.size() << " samples";
    std::printf("GCV, %zu samples: lambda %.6g (scipy %.6g), values within %.2e\n", x.size(),
                s->lambda, c["lam"].get<double>(), worst);
  }
}

}  // namespace
}  // namespace kinema::mocap
