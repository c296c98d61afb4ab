#include "kinema/curve/easing.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "kinema/math/types.hpp"

namespace kinema::curve {
namespace {

constexpr EasingFunction kAll[] = {EasingFunction::kSine,   EasingFunction::kQuad,
                                   EasingFunction::kCubic,  EasingFunction::kQuart,
                                   EasingFunction::kQuint,  EasingFunction::kExpo,
                                   EasingFunction::kCirc,   EasingFunction::kBack,
                                   EasingFunction::kBounce, EasingFunction::kElastic};
constexpr EasingMode kModes[] = {EasingMode::kIn, EasingMode::kOut, EasingMode::kInOut};

TEST(Easing, MeetsBothKeys) {
  for (EasingFunction f : kAll) {
    for (EasingMode m : kModes) {
      EXPECT_NEAR(ease(f, m, 0.0, 2.0, 3.0, 4.0), 2.0, 1e-12)
          << to_string(f) << " " << to_string(m);
      EXPECT_NEAR(ease(f, m, 4.0, 2.0, 3.0, 4.0), 5.0, 1e-12)
          << to_string(f) << " " << to_string(m);
    }
  }
}

TEST(Easing, ClosedForms) {
  // Ease-in power n is u^n; ease-out mirrors it: out(u) = 1 − in(1 − u).
  const double u = 0.3;
  EXPECT_NEAR(ease(EasingFunction::kQuad, EasingMode::kIn, u, 0, 1, 1), u * u, 1e-15);
  EXPECT_NEAR(ease(EasingFunction::kCubic, EasingMode::kIn, u, 0, 1, 1), u * u * u, 1e-15);
  EXPECT_NEAR(ease(EasingFunction::kQuint, EasingMode::kIn, u, 0, 1, 1), std::pow(u, 5), 1e-15);
  EXPECT_NEAR(ease(EasingFunction::kSine, EasingMode::kInOut, u, 0, 1, 1),
              0.5 - 0.5 * std::cos(math::kPi * u), 1e-15);
  EXPECT_NEAR(ease(EasingFunction::kCirc, EasingMode::kIn, u, 0, 1, 1), 1 - std::sqrt(1 - u * u),
              1e-15);
  for (EasingFunction f : {EasingFunction::kSine, EasingFunction::kQuad, EasingFunction::kCubic,
                           EasingFunction::kQuart, EasingFunction::kQuint, EasingFunction::kCirc,
                           EasingFunction::kBack, EasingFunction::kBounce}) {
    for (double x : {0.1, 0.37, 0.5, 0.8}) {
      EXPECT_NEAR(ease(f, EasingMode::kOut, x, 0, 1, 1),
                  1.0 - ease(f, EasingMode::kIn, 1 - x, 0, 1, 1), 1e-14)
          << to_string(f);
      // In-out is point-symmetric about the middle.
      EXPECT_NEAR(ease(f, EasingMode::kInOut, x, 0, 1, 1),
                  1.0 - ease(f, EasingMode::kInOut, 1 - x, 0, 1, 1), 1e-14)
          << to_string(f);
    }
  }
  // Exponential easing is rescaled to meet its keys: exactly 0 at u = 0 and continuous there.
  EXPECT_NEAR(ease(EasingFunction::kExpo, EasingMode::kIn, 1e-9, 0, 1, 1), 0.0, 1e-9);
}

TEST(Easing, BackOvershootsAndElasticOscillates) {
  double lowest = 0.0;
  for (int i = 0; i <= 100; ++i)
    lowest = std::min(lowest, ease(EasingFunction::kBack, EasingMode::kIn, i / 100.0, 0, 1, 1));
  // Penner's s = 1.70158 gives a 10 % undershoot.
  EXPECT_NEAR(lowest, -0.1, 0.002);
  const EasingParameters bigger{.back = 3.0};
  double lowest3 = 0.0;
  for (int i = 0; i <= 100; ++i)
    lowest3 =
        std::min(lowest3, ease(EasingFunction::kBack, EasingMode::kIn, i / 100.0, 0, 1, 1, bigger));
  EXPECT_LT(lowest3, lowest);
  int sign_changes = 0;
  double previous = 0.0;
  for (int i = 1; i < 1000; ++i) {
    const double v = ease(EasingFunction::kElastic, EasingMode::kOut, i / 1000.0, 0, 1, 1,
                          {.amplitude = 1.0, .period = 0.3}) -
                     1.0;
    if (i > 1 && (v > 0) != (previous > 0)) ++sign_changes;
    previous = v;
  }
  EXPECT_GE(sign_changes, 4);
}

TEST(Easing, AutoModes) {
  EXPECT_EQ(resolve_easing_mode(EasingFunction::kQuad, EasingMode::kAuto), EasingMode::kIn);
  EXPECT_EQ(resolve_easing_mode(EasingFunction::kBounce, EasingMode::kAuto), EasingMode::kOut);
  EXPECT_EQ(resolve_easing_mode(EasingFunction::kElastic, EasingMode::kInOut), EasingMode::kInOut);
}

TEST(Easing, NamesRoundTripAndBadNamesFail) {
  for (EasingFunction f : kAll) EXPECT_EQ(parse_easing_function(to_string(f)).value(), f);
  for (EasingMode m : {EasingMode::kAuto, EasingMode::kIn, EasingMode::kOut, EasingMode::kInOut}) {
    EXPECT_EQ(parse_easing_mode(to_string(m)).value(), m);
  }
  const auto bad = parse_easing_function("springy");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("elastic"), std::string::npos);
  EXPECT_FALSE(parse_easing_mode("EASE_IN"));
}

}  // namespace
}  // namespace kinema::curve
