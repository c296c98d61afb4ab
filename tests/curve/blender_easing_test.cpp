// kinema's easing against Blender 3.4's F-curve evaluation (tests/oracle/blender_easing.py writes
// the reference; ctest runs it first as a fixture). Run: kinema_curve_blender_tests ORACLE_DIR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"

#include "kinema/curve/easing.hpp"

namespace kinema::curve {
namespace {

TEST(BlenderOracle, EasingMatchesBlender) {
  const std::string file = test::oracle_dir() + "/blender_easing.json";
  if (test::oracle_dir().empty() || !std::filesystem::exists(file)) {
    GTEST_SKIP() << "Blender reference not found (needs Debian's blender; run through ctest)";
  }
  std::ifstream in(file);
  const nlohmann::json data = nlohmann::json::parse(in);
  std::size_t samples = 0;
  double worst = 0.0;
  for (const auto& c : data.at("cases")) {
    const EasingFunction f = parse_easing_function(c.at("function").get<std::string>()).value();
    const EasingMode m = parse_easing_mode(c.at("mode").get<std::string>()).value();
    const double t0 = c.at("t0"), t1 = c.at("t1"), v0 = c.at("v0"), v1 = c.at("v1");
    const EasingParameters p{
        .back = c.at("back"), .amplitude = c.at("amplitude"), .period = c.at("period")};
    const auto& times = c.at("times");
    const auto& values = c.at("values");
    for (std::size_t i = 0; i < times.size(); ++i) {
      const double t = times[i];
      const double expected = values[i];
      // Blender holds the key value outside the segment and at the second key.
      double ours = t <= t0 ? v0 : (t >= t1 ? v1 : ease(f, m, t - t0, v0, v1 - v0, t1 - t0, p));
      const double error = std::abs(ours - expected) / std::max(1.0, std::abs(expected));
      worst = std::max(worst, error);
      EXPECT_LE(error, 1e-5) << to_string(f) << " " << to_string(m) << " t=" << t << " (segment "
                             << t0 << ".." << t1 << ", values " << v0 << ".." << v1 << ", back "
                             << p.back << ", amplitude " << p.amplitude << ", period " << p.period
                             << "): kinema " << ours << ", Blender " << expected;
      ++samples;
    }
  }
  std::printf("compared %zu easing samples with Blender %s, worst relative difference %.2g\n",
              samples, data.at("blender").get<std::string>().c_str(), worst);
}

}  // namespace
}  // namespace kinema::curve
