// kinema's F-curves against Blender 3.4 (tests/oracle/blender_fcurve.py writes the reference; ctest
// runs it first as a fixture): the computed handles, and the values at 1000 times per curve.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"

#include "kinema/curve/fcurve.hpp"

namespace kinema::curve {
namespace {

FCurveDesc desc_from(const nlohmann::json& c) {
  FCurveDesc d;
  d.extrapolation = parse_extrapolation(c.at("extrapolation").get<std::string>()).value();
  for (const auto& k : c.at("keys")) {
    Key key;
    key.time = k.at("t");
    key.value = k.at("v");
    key.interpolation = parse_interpolation(k.at("interpolation").get<std::string>()).value();
    key.easing = parse_easing_mode(k.at("easing").get<std::string>()).value();
    key.easing_parameters = {
        .back = k.at("back"), .amplitude = k.at("amplitude"), .period = k.at("period")};
    key.left_type = parse_handle_type(k.at("left_type").get<std::string>()).value();
    key.right_type = parse_handle_type(k.at("right_type").get<std::string>()).value();
    key.left_handle = math::Vec2(k.at("left")[0].get<double>(), k.at("left")[1].get<double>());
    key.right_handle = math::Vec2(k.at("right")[0].get<double>(), k.at("right")[1].get<double>());
    d.keys.push_back(key);
  }
  return d;
}

class BlenderFcurveOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = test::oracle_dir() + "/blender_fcurve.json";
    if (test::oracle_dir().empty() || !std::filesystem::exists(file_)) {
      GTEST_SKIP() << "Blender reference not found (needs Debian's blender; run through ctest)";
    }
    std::ifstream in(file_);
    data_ = nlohmann::json::parse(in);
  }
  std::string file_;
  nlohmann::json data_;
};

double relative(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

TEST_F(BlenderFcurveOracle, HandlesMatch) {
  double worst = 0.0;
  int index = 0;
  for (const auto& c : data_.at("curves")) {
    const auto curve = FCurve::build(desc_from(c));
    ASSERT_TRUE(curve) << curve.error().message;
    const auto& keys = c.at("keys");
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const Key& k = curve->keys()[i];
      const double bl[2] = {keys[i].at("blender_left")[0], keys[i].at("blender_left")[1]};
      const double br[2] = {keys[i].at("blender_right")[0], keys[i].at("blender_right")[1]};
      const double e =
          std::max({relative(k.left_handle.x(), bl[0]), relative(k.left_handle.y(), bl[1]),
                    relative(k.right_handle.x(), br[0]), relative(k.right_handle.y(), br[1])});
      worst = std::max(worst, e);
      EXPECT_LE(e, 1e-5) << "curve " << index << " key " << i << " (" << to_string(k.left_type)
                         << "/" << to_string(k.right_type) << "): kinema left ("
                         << k.left_handle.transpose() << ") right (" << k.right_handle.transpose()
                         << "), Blender left (" << bl[0] << " " << bl[1] << ") right (" << br[0]
                         << " " << br[1] << ")";
    }
    ++index;
  }
  std::printf("handles of %d curves: worst relative difference %.2g\n", index, worst);
}

// Blender evaluates in float32: times carry ~6e-8 relative error and its cubic root solve a few
// 1e-7 of the segment, so where the curve is steep in time the value error is the slope times that.
// Outside the key range the slope comes from float32 handles; there the curve is compared with
// Blender's own handles, so the test checks the extrapolation itself.
TEST_F(BlenderFcurveOracle, ValuesMatch) {
  double worst = 0.0;
  double worst_of_range = 0.0;
  std::size_t beyond_plain_bound = 0;  // within the slope allowance only
  std::size_t samples = 0;
  int index = 0;
  for (const auto& c : data_.at("curves")) {
    const auto curve = FCurve::build(desc_from(c));
    ASSERT_TRUE(curve);
    FCurveDesc with_blender_handles = desc_from(c);
    for (std::size_t i = 0; i < with_blender_handles.keys.size(); ++i) {
      Key& k = with_blender_handles.keys[i];
      const auto& bk = c.at("keys")[i];
      k.left_type = k.right_type = HandleType::kFree;
      k.left_handle = math::Vec2(bk.at("blender_left")[0].get<double>(),
                                 bk.at("blender_left")[1].get<double>());
      k.right_handle = math::Vec2(bk.at("blender_right")[0].get<double>(),
                                  bk.at("blender_right")[1].get<double>());
    }
    const auto reference = FCurve::build(with_blender_handles);
    ASSERT_TRUE(reference);
    const auto keys = curve->keys();
    const double span = keys.back().time - keys.front().time;
    EXPECT_GE(c.at("samples").size(), 1000u) << "curve " << index;
    double scale = 1.0;  // the curve's value range: the scale of "relative" for a whole curve
    for (const auto& s : c.at("samples")) scale = std::max(scale, std::abs(s[1].get<double>()));
    for (const auto& s : c.at("samples")) {
      const double t = s[0];
      const double expected = s[1];
      const bool outside = t < keys.front().time || t > keys.back().time;
      const FCurve& used = outside ? reference.value() : curve.value();
      const double ours = used.evaluate(t);
      const double h = 1e-4 * std::max(1.0, span);
      const double slope = std::abs(used.evaluate(t + h) - used.evaluate(t - h)) / (2 * h);
      const double float_time = 2e-7 * (std::abs(t) + span);
      const double tolerance = 1e-5 * std::max(1.0, std::abs(expected)) + slope * float_time;
      const double e = std::abs(ours - expected);
      worst = std::max(worst, e / std::max(1.0, std::abs(expected)));
      worst_of_range = std::max(worst_of_range, e / scale);
      if (e > 1e-5 * std::max(1.0, std::abs(expected))) ++beyond_plain_bound;
      EXPECT_LE(e, tolerance) << "curve " << index << " at t = " << t << ": kinema " << ours
                              << ", Blender " << expected << " (slope " << slope << ")";
      ++samples;
    }
    ++index;
  }
  std::printf(
      "compared %zu F-curve samples with Blender %s, worst difference %.2g relative to the value, "
      "%.2g relative to the curve's range; %zu samples beyond 1e-5 relative, all on steep segments "
      "within slope × float32 time resolution\n",
      samples, data_.at("blender").get<std::string>().c_str(), worst, worst_of_range,
      beyond_plain_bound);
}

}  // namespace
}  // namespace kinema::curve
