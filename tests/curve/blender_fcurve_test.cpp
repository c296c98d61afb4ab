// kinema's F-curves against Blender 3.4 (tests/oracle/blender_fcurve.py writes the reference; ctest
// runs it first as a fixture): the computed handles, and the values at 1000 times per curve, in
// both auto-handle smoothing modes ('NONE' and 'CONT_ACCEL'), reported per mode.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "kinema_test/oracle.hpp"

#include "kinema/curve/fcurve.hpp"

namespace kinema::curve {
namespace {

FCurveDesc desc_from(const nlohmann::json& c) {
  FCurveDesc d;
  d.extrapolation = parse_extrapolation(c.at("extrapolation").get<std::string>()).value();
  d.auto_smoothing = parse_auto_smoothing(c.value("auto_smoothing", "none")).value();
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

constexpr double kFloat32 = 0x1p-24;  // float32 rounding, relative

// Blender stores handle times in float32: a handle at time x is off by up to 2^-24 |x|, so a fixed
// handle's time length, which enters the continuous-acceleration system through its correction
// 1 − 3 · length / interval, is off by 3 · 2^-24 |x| / interval. The handle heights solved from
// it move relatively by that much, amplified along the run (a margin of 32). As a bound per curve:
// the largest key time over the shortest interval.
double float32_handle_resolution(const nlohmann::json& keys) {
  double largest_time = 0.0, shortest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const double t = keys[i].at("t");
    largest_time = std::max(largest_time, std::abs(t));
    if (i > 0) shortest = std::min(shortest, t - keys[i - 1].at("t").get<double>());
  }
  return keys.size() < 2 ? 0.0 : 32.0 * 3.0 * kFloat32 * largest_time / shortest;
}

// Per smoothing mode: how many curves, and the worst difference seen.
struct ModeStats {
  int curves = 0;
  double worst = 0.0;
  double worst_of_range = 0.0;
  std::size_t samples = 0;
  std::size_t beyond_plain_bound = 0;
  double wrong_mode_of_range = 0.0;  // the curves evaluated in the other smoothing mode
};

TEST_F(BlenderFcurveOracle, HandlesMatch) {
  std::array<ModeStats, 2> modes{};
  int index = 0;
  for (const auto& c : data_.at("curves")) {
    const FCurveDesc desc = desc_from(c);
    ModeStats& mode = modes[static_cast<std::size_t>(desc.auto_smoothing)];
    ++mode.curves;
    double& worst = mode.worst;
    const auto curve = FCurve::build(desc);
    ASSERT_TRUE(curve) << curve.error().message;
    const auto& keys = c.at("keys");
    const double resolution = desc.auto_smoothing == AutoSmoothing::kContinuousAcceleration
                                  ? float32_handle_resolution(keys)
                                  : 0.0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const Key& k = curve->keys()[i];
      const double bl[2] = {keys[i].at("blender_left")[0], keys[i].at("blender_left")[1]};
      const double br[2] = {keys[i].at("blender_right")[0], keys[i].at("blender_right")[1]};
      const double e =
          std::max({relative(k.left_handle.x(), bl[0]), relative(k.left_handle.y(), bl[1]),
                    relative(k.right_handle.x(), br[0]), relative(k.right_handle.y(), br[1])});
      // The heights' allowance for Blender's float32 handle times (0 without smoothing).
      const double height = std::max(std::abs(bl[1] - k.value), std::abs(br[1] - k.value));
      const double allowance = resolution * height / std::max(1.0, std::abs(k.value) + height);
      worst = std::max(worst, e);
      ++mode.samples;
      if (e > 1e-5) ++mode.beyond_plain_bound;
      EXPECT_LE(e, 1e-5 + allowance)
          << "curve " << index << " key " << i << " (" << to_string(k.left_type) << "/"
          << to_string(k.right_type) << "): kinema left (" << k.left_handle.transpose()
          << ") right (" << k.right_handle.transpose() << "), Blender left (" << bl[0] << " "
          << bl[1] << ") right (" << br[0] << " " << br[1] << ")";
    }
    ++index;
  }
  for (const AutoSmoothing m : {AutoSmoothing::kNone, AutoSmoothing::kContinuousAcceleration}) {
    const ModeStats& mode = modes[static_cast<std::size_t>(m)];
    EXPECT_GE(mode.curves, 300) << to_string(m) << ": the reference has too few curves";
    // Beyond 1e-5 only within the float32 allowance, and rarely.
    EXPECT_LE(mode.beyond_plain_bound, mode.samples / 100) << to_string(m);
    std::printf(
        "auto_smoothing %s: %zu keys' handles of %d curves, worst relative difference %.2g; %zu "
        "beyond 1e-5, each checked against the allowance for Blender's float32 handle times\n",
        std::string(to_string(m)).c_str(), mode.samples, mode.curves, mode.worst,
        mode.beyond_plain_bound);
  }
}

// Blender evaluates in float32: times carry ~6e-8 relative error and its cubic root solve a few
// 1e-7 of the segment, so where the curve is steep in time the value error is the slope times that;
// and it sums the value cubic's power-form coefficients in float32, which reach several times the
// largest control value (16 × 2^-24 of the largest key or handle value of the curve).
// Outside the key range the slope comes from float32 handles; there the curve is compared with
// Blender's own handles, so the test checks the extrapolation itself.
TEST_F(BlenderFcurveOracle, ValuesMatch) {
  std::array<ModeStats, 2> modes{};
  int index = 0;
  for (const auto& c : data_.at("curves")) {
    const FCurveDesc desc = desc_from(c);
    ModeStats& mode = modes[static_cast<std::size_t>(desc.auto_smoothing)];
    ++mode.curves;
    double& worst = mode.worst;
    double& worst_of_range = mode.worst_of_range;
    std::size_t& beyond_plain_bound = mode.beyond_plain_bound;  // within the slope allowance only
    std::size_t& samples = mode.samples;
    const auto curve = FCurve::build(desc);
    ASSERT_TRUE(curve);
    // The other mode, to show what the smoothing mode changes against Blender.
    FCurveDesc other_mode = desc;
    other_mode.auto_smoothing = desc.auto_smoothing == AutoSmoothing::kNone
                                    ? AutoSmoothing::kContinuousAcceleration
                                    : AutoSmoothing::kNone;
    const auto wrong_mode = FCurve::build(other_mode);
    ASSERT_TRUE(wrong_mode);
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
    double largest_control = 0.0;
    for (const Key& k : with_blender_handles.keys) {
      largest_control = std::max({largest_control, std::abs(k.value), std::abs(k.left_handle.y()),
                                  std::abs(k.right_handle.y())});
    }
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
      const double tolerance = 1e-5 * std::max(1.0, std::abs(expected)) + slope * float_time +
                               16.0 * kFloat32 * largest_control;
      const double e = std::abs(ours - expected);
      if (!outside) {
        mode.wrong_mode_of_range = std::max(mode.wrong_mode_of_range,
                                            std::abs(wrong_mode->evaluate(t) - expected) / scale);
      }
      worst = std::max(worst, e / std::max(1.0, std::abs(expected)));
      worst_of_range = std::max(worst_of_range, e / scale);
      if (e > 1e-5 * std::max(1.0, std::abs(expected))) ++beyond_plain_bound;
      EXPECT_LE(e, tolerance) << "curve " << index << " at t = " << t << ": kinema " << ours
                              << ", Blender " << expected << " (slope " << slope << ")";
      ++samples;
    }
    ++index;
  }
  for (const AutoSmoothing m : {AutoSmoothing::kNone, AutoSmoothing::kContinuousAcceleration}) {
    const ModeStats& mode = modes[static_cast<std::size_t>(m)];
    EXPECT_GE(mode.curves, 300) << to_string(m) << ": the reference has too few curves";
    // Beyond 1e-5 only on steep segments (within the slope allowance checked above), and rarely.
    EXPECT_LE(mode.beyond_plain_bound, mode.samples / 200) << to_string(m);
    // The mode matters: the same keys in the other mode are far from Blender.
    EXPECT_GT(mode.wrong_mode_of_range, 0.1) << to_string(m);
    std::printf(
        "auto_smoothing %s: compared %zu F-curve samples of %d curves with Blender %s, worst "
        "difference %.2g relative to the value, %.2g relative to the curve's range; %zu samples "
        "beyond 1e-5 relative, each checked against Blender's float32 allowance (steep "
        "segments: slope × time resolution; large handles: the value cubic's rounding). In the "
        "other mode the "
        "same keys are up to %.2g of the curve's range away\n",
        std::string(to_string(m)).c_str(), mode.samples, mode.curves,
        data_.at("blender").get<std::string>().c_str(), mode.worst, mode.worst_of_range,
        mode.beyond_plain_bound, mode.wrong_mode_of_range);
  }
}

}  // namespace
}  // namespace kinema::curve
