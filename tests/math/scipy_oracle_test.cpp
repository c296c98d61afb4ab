// kinema's 24 Euler conventions against scipy.spatial.transform.Rotation
// (tests/oracle/scipy_euler.py writes the reference; ctest runs it first as a fixture). Run:
// kinema_math_scipy_tests ORACLE_DIR.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "kinema_test/oracle.hpp"

#include "kinema/math/euler.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::math {
namespace {

std::vector<double> read_f64(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<double> v;
  if (!in) return v;
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  v.resize(bytes / sizeof(double));
  in.read(reinterpret_cast<char*>(v.data()),
          static_cast<std::streamsize>(v.size() * sizeof(double)));
  return v;
}

class ScipyOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::oracle_dir().empty() || !std::filesystem::exists(test::oracle_dir() + "/quats.f64")) {
      GTEST_SKIP() << "scipy reference data not found (needs python3-scipy; run through ctest)";
    }
  }
};

TEST_F(ScipyOracle, FromEulerMatchesScipyFor24Conventions) {
  std::size_t total = 0;
  for (const EulerConvention& c : EulerConvention::all()) {
    const auto angles = read_f64(test::oracle_dir() + "/" + to_string(c) + ".angles.f64");
    const auto quats = read_f64(test::oracle_dir() + "/" + to_string(c) + ".quat.f64");
    ASSERT_EQ(angles.size() / 3, quats.size() / 4) << to_string(c);
    ASSERT_GE(angles.size() / 3, 100000U);
    double worst = 0.0;
    double worst_round_trip = 0.0;
    for (std::size_t i = 0; i < angles.size() / 3; ++i) {
      const Vec3 a(angles[3 * i], angles[3 * i + 1], angles[3 * i + 2]);
      const Quat ref(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]);
      const Quat ours = quat_from_euler(a, c);
      worst = std::max(worst, max_abs_difference_up_to_sign(ours, ref));
      // euler → quat → euler → quat reproduces the rotation (gimbal neighbourhoods included).
      const EulerAngles e = euler_from_quat(ours, c);
      worst_round_trip = std::max(
          worst_round_trip, max_abs_difference_up_to_sign(quat_from_euler(e.angles, c), ours));
    }
    EXPECT_LE(worst, 1e-12) << to_string(c);
    EXPECT_LE(worst_round_trip, 2e-9) << to_string(c);  // ≤ the 1e-9 offset neglected at a lock
    total += angles.size() / 3;
  }
  std::printf("compared %zu angle triples over 24 conventions with scipy\n", total);
}

TEST_F(ScipyOracle, AsEulerMatchesScipyAwayFromGimbalLock) {
  const auto quats = read_f64(test::oracle_dir() + "/quats.f64");
  for (const EulerConvention& c : EulerConvention::all()) {
    const auto ref = read_f64(test::oracle_dir() + "/" + to_string(c) + ".euler.f64");
    ASSERT_EQ(ref.size() / 3, quats.size() / 4);
    double worst = 0.0;
    for (std::size_t i = 0; i < quats.size() / 4; ++i) {
      const Quat q(quats[4 * i], quats[4 * i + 1], quats[4 * i + 2], quats[4 * i + 3]);
      const Vec3 r(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]);
      const EulerAngles e = euler_from_quat(q, c);
      // The same rotation in any case; the same angles (up to ±π wrap) where not near a lock,
      // where scipy's matrix-based extraction loses digits.
      EXPECT_LE(max_abs_difference_up_to_sign(quat_from_euler(r, c), q), 1e-9);
      const double offset = c.is_proper() ? 0.0 : kHalfPi;
      if (std::abs(std::remainder(r[1] - offset, kPi)) < 1e-3) continue;
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(std::remainder(e.angles[k] - r[k], kTwoPi)));
    }
    EXPECT_LE(worst, 1e-9) << to_string(c);
  }
}

}  // namespace
}  // namespace kinema::math
