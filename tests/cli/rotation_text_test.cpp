#include "kinema/cli/rotation_text.hpp"

#include <gtest/gtest.h>

#include "kinema_test/matchers.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/quaternion.hpp"

namespace kinema::cli {
namespace {

RotationFormat fmt_of(const char* name) { return parse_rotation_format(name).value(); }

TEST(RotationText, FormatsParse) {
  EXPECT_EQ(fmt_of("quat").count(), 4U);
  EXPECT_EQ(fmt_of("matrix").count(), 9U);
  EXPECT_EQ(fmt_of("axis-angle").count(), 4U);
  EXPECT_EQ(fmt_of("rotvec").count(), 3U);
  EXPECT_EQ(math::to_string(fmt_of("euler:ZXZ").euler), "ZXZ");
  for (const char* bad : {"", "quaternion", "euler:", "euler:xx", "euler:xyzz", "Quat"}) {
    EXPECT_FALSE(parse_rotation_format(bad)) << bad;
  }
}

TEST(RotationText, EveryFormatRoundTrips) {
  math::SplitMix64 rng(71);
  for (const char* name :
       {"quat", "matrix", "axis-angle", "rotvec", "euler:xyz", "euler:ZYX", "euler:zxz"}) {
    for (bool degrees : {false, true}) {
      for (int i = 0; i < 200; ++i) {
        const math::Quat q = math::random_rotation(rng);
        const std::string text = format_rotation(q, fmt_of(name), degrees);
        auto back = parse_rotation(text, fmt_of(name), degrees);
        ASSERT_TRUE(back) << name << ": " << text << ": " << back.error().message;
        EXPECT_ROTATION_NEAR(back.value(), q, 1e-14) << name << " " << text;
      }
    }
  }
}

TEST(RotationText, SeventeenDigitsAndPositiveW) {
  const math::Quat q(-0.5, 0.5, -0.5, 0.5);
  EXPECT_EQ(format_rotation(q, fmt_of("quat"), false), "0.5 -0.5 0.5 -0.5");
  const std::array<double, 2> v{0.1, -0.0};
  EXPECT_EQ(format_numbers(v), "0.10000000000000001 0");
}

TEST(RotationText, MalformedLinesSayWhy) {
  const auto quat = fmt_of("quat");
  struct Case {
    const char* line;
    const char* reason;
  };
  for (const Case& c :
       {Case{"1 0 0", "expected 4 numbers, found 3"}, Case{"1 0 0 0 0", "found more"},
        Case{"1 0 x 0", "field 3 'x' is not a number"}, Case{"1 0 nan 0", "not a finite"},
        Case{"1 0 inf 0", "not a finite"}, Case{"0 0 0 0", "zero"}, Case{"1,0,0,0", "not a number"},
        Case{"1 0 0 1e999", "out of the range"}, Case{"", "found 0"}}) {
    auto r = parse_rotation(c.line, quat, false);
    ASSERT_FALSE(r) << c.line;
    EXPECT_NE(r.error().message.find(c.reason), std::string::npos)
        << c.line << " -> " << r.error().message;
  }
  auto m = parse_rotation("1 0 0 0 1 0 0 0 -1", fmt_of("matrix"), false);
  ASSERT_FALSE(m);
  EXPECT_NE(m.error().message.find("not a rotation matrix"), std::string::npos);
  EXPECT_FALSE(parse_rotation("2 0 0 0 2 0 0 0 2", fmt_of("matrix"), false));
  EXPECT_FALSE(parse_rotation("0 0 0 1", fmt_of("axis-angle"), false));
  EXPECT_TRUE(parse_rotation("0 0 0 0", fmt_of("axis-angle"), false));  // zero angle: identity
  EXPECT_TRUE(parse_rotation("+1 -0 0 0\r", quat, false));
  EXPECT_FALSE(parse_rotation("1e308 1e308 1e308", fmt_of("rotvec"), true));
}

TEST(RotationText, DegreesApplyToAngles) {
  auto q = parse_rotation("0 0 1 90", fmt_of("axis-angle"), true);
  ASSERT_TRUE(q);
  EXPECT_ROTATION_NEAR(q.value(), math::quat_from_axis_angle({math::Vec3::UnitZ(), math::kHalfPi}),
                       1e-16);
  EXPECT_EQ(format_rotation(q.value(), fmt_of("rotvec"), true).substr(0, 9),
            "0 0 89.99");  // 90 to 1 ulp
  EXPECT_EQ(format_rotation(q.value(), fmt_of("euler:xyz"), true), "0 0 90");
}

}  // namespace
}  // namespace kinema::cli
