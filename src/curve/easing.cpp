#include "kinema/curve/easing.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "kinema/math/types.hpp"

namespace kinema::curve {
namespace {

using math::kTwoPi;
// Exponential easing starts at 2^-10, not 0; Blender rescales so the segment meets its keys.
constexpr double kPowMin = 0.0009765625;
constexpr double kPowScale = 1.0 / (1.0 - kPowMin);

// Blender 3.4 uses the overshoot as given: 0 is a plain cubic without overshoot.
double back_in(double t, double b, double c, double d, double s) {
  t /= d;
  return c * t * t * ((s + 1.0) * t - s) + b;
}
double back_out(double t, double b, double c, double d, double s) {
  t = t / d - 1.0;
  return c * (t * t * ((s + 1.0) * t + s) + 1.0) + b;
}
double back_in_out(double t, double b, double c, double d, double s) {
  s *= 1.525;
  t /= d / 2.0;
  if (t < 1.0) return c / 2.0 * (t * t * ((s + 1.0) * t - s)) + b;
  t -= 2.0;
  return c / 2.0 * (t * t * ((s + 1.0) * t + s) + 2.0) + b;
}

double bounce_out(double t, double b, double c, double d) {
  t /= d;
  if (t < 1.0 / 2.75) return c * (7.5625 * t * t) + b;
  if (t < 2.0 / 2.75) {
    t -= 1.5 / 2.75;
    return c * (7.5625 * t * t + 0.75) + b;
  }
  if (t < 2.5 / 2.75) {
    t -= 2.25 / 2.75;
    return c * (7.5625 * t * t + 0.9375) + b;
  }
  t -= 2.625 / 2.75;
  return c * (7.5625 * t * t + 0.984375) + b;
}
double bounce_in(double t, double b, double c, double d) {
  return c - bounce_out(d - t, 0.0, c, d) + b;
}
double bounce_in_out(double t, double b, double c, double d) {
  if (t < d / 2.0) return bounce_in(t * 2.0, 0.0, c, d) * 0.5 + b;
  return bounce_out(t * 2.0 - d, 0.0, c, d) * 0.5 + c * 0.5 + b;
}

double expo_in(double t, double b, double c, double d) {
  if (t == 0.0) return b;
  return c * (std::pow(2.0, 10.0 * (t / d - 1.0)) - kPowMin) * kPowScale + b;
}
double expo_out(double t, double b, double c, double d) {
  if (t == 0.0) return b;
  return c * (1.0 - (std::pow(2.0, -10.0 * t / d) - kPowMin) * kPowScale) + b;
}
double expo_in_out(double t, double b, double c, double d) {
  d *= 0.5;
  if (t == 0.0) return b;
  if (t < d) return expo_in(t, b, c / 2.0, d);
  return expo_out(t - d, b + c / 2.0, c / 2.0, d);
}

// When the amplitude is below the change the oscillation is scaled down, and near the key it is
// blended in linearly over a quarter period, so the curve does not jump there.
double elastic_blend(double t, double c, double d, double amplitude, double s, double f) {
  if (c != 0.0) {
    const double quarter = std::abs(s);
    f = amplitude != 0.0 ? f * amplitude / std::abs(c) : 0.0;
    if (std::abs(t * d) < quarter) {
      const double l = std::abs(t * d) / quarter;
      f = f * l + (1.0 - l);
    }
  }
  return f;
}

struct ElasticSetup {
  double amplitude;
  double s;
  double f;
};

ElasticSetup elastic_setup(double t, double c, double d, double amplitude, double period) {
  if (amplitude == 0.0 || amplitude < std::abs(c)) {
    const double s = period / 4.0;
    return {c, s, elastic_blend(t, c, d, amplitude, s, 1.0)};
  }
  return {amplitude, period / kTwoPi * std::asin(c / amplitude), 1.0};
}

double elastic_in(double t, double b, double c, double d, double amplitude, double period) {
  if (t == 0.0) return b;
  t /= d;
  if (t == 1.0) return b + c;
  t -= 1.0;
  if (period == 0.0) period = d * 0.3;
  const ElasticSetup e = elastic_setup(t, c, d, amplitude, period);
  return -e.f *
             (e.amplitude * std::pow(2.0, 10.0 * t) * std::sin((t * d - e.s) * kTwoPi / period)) +
         b;
}
double elastic_out(double t, double b, double c, double d, double amplitude, double period) {
  if (t == 0.0) return b;
  t /= d;
  if (t == 1.0) return b + c;
  t = -t;
  if (period == 0.0) period = d * 0.3;
  const ElasticSetup e = elastic_setup(t, c, d, amplitude, period);
  return e.f * (e.amplitude * std::pow(2.0, 10.0 * t) * std::sin((t * d - e.s) * kTwoPi / period)) +
         c + b;
}
double elastic_in_out(double t, double b, double c, double d, double amplitude, double period) {
  if (t == 0.0) return b;
  t /= d / 2.0;
  if (t == 2.0) return b + c;
  t -= 1.0;
  if (period == 0.0) period = d * (0.3 * 1.5);
  const ElasticSetup e = elastic_setup(t, c, d, amplitude, period);
  if (t < 0.0) {
    return -0.5 * e.f *
               (e.amplitude * std::pow(2.0, 10.0 * t) * std::sin((t * d - e.s) * kTwoPi / period)) +
           b;
  }
  t = -t;
  return 0.5 * e.f *
             (e.amplitude * std::pow(2.0, 10.0 * t) * std::sin((t * d - e.s) * kTwoPi / period)) +
         c + b;
}

// Polynomial families: ease-in is c·u^n; ease-out mirrors it; in-out joins the halves.
double power_in(int n, double t, double b, double c, double d) {
  return c * std::pow(t / d, n) + b;
}
double power_out(int n, double t, double b, double c, double d) {
  const double u = t / d - 1.0;
  return (n % 2 == 1) ? c * (std::pow(u, n) + 1.0) + b : -c * (std::pow(u, n) - 1.0) + b;
}
double power_in_out(int n, double t, double b, double c, double d) {
  double u = t / (d / 2.0);
  if (u < 1.0) return c / 2.0 * std::pow(u, n) + b;
  u -= 2.0;
  return (n % 2 == 1) ? c / 2.0 * (std::pow(u, n) + 2.0) + b
                      : -c / 2.0 * (std::pow(u, n) - 2.0) + b;
}

constexpr std::array<std::string_view, 10> kFunctionNames{
    "sine", "quad", "cubic", "quart", "quint", "expo", "circ", "back", "bounce", "elastic"};
constexpr std::array<std::string_view, 4> kModeNames{"auto", "ease_in", "ease_out", "ease_in_out"};

}  // namespace

EasingMode resolve_easing_mode(EasingFunction function, EasingMode mode) noexcept {
  if (mode != EasingMode::kAuto) return mode;
  const bool dynamic = function == EasingFunction::kBack || function == EasingFunction::kBounce ||
                       function == EasingFunction::kElastic;
  return dynamic ? EasingMode::kOut : EasingMode::kIn;
}

double ease(EasingFunction function, EasingMode mode, double t, double b, double c, double d,
            const EasingParameters& p) {
  mode = resolve_easing_mode(function, mode);
  const int n = function == EasingFunction::kQuad    ? 2
                : function == EasingFunction::kCubic ? 3
                : function == EasingFunction::kQuart ? 4
                                                     : 5;
  switch (function) {
    case EasingFunction::kSine:
      if (mode == EasingMode::kIn) return -c * std::cos(t / d * math::kHalfPi) + c + b;
      if (mode == EasingMode::kOut) return c * std::sin(t / d * math::kHalfPi) + b;
      return -c / 2.0 * (std::cos(math::kPi * t / d) - 1.0) + b;
    case EasingFunction::kQuad:
    case EasingFunction::kCubic:
    case EasingFunction::kQuart:
    case EasingFunction::kQuint:
      if (mode == EasingMode::kIn) return power_in(n, t, b, c, d);
      if (mode == EasingMode::kOut) return power_out(n, t, b, c, d);
      return power_in_out(n, t, b, c, d);
    case EasingFunction::kExpo:
      if (mode == EasingMode::kIn) return expo_in(t, b, c, d);
      if (mode == EasingMode::kOut) return expo_out(t, b, c, d);
      return expo_in_out(t, b, c, d);
    case EasingFunction::kCirc: {
      if (mode == EasingMode::kIn) {
        const double u = t / d;
        return -c * (std::sqrt(1.0 - u * u) - 1.0) + b;
      }
      if (mode == EasingMode::kOut) {
        const double u = t / d - 1.0;
        return c * std::sqrt(1.0 - u * u) + b;
      }
      double u = t / (d / 2.0);
      if (u < 1.0) return -c / 2.0 * (std::sqrt(1.0 - u * u) - 1.0) + b;
      u -= 2.0;
      return c / 2.0 * (std::sqrt(1.0 - u * u) + 1.0) + b;
    }
    case EasingFunction::kBack:
      if (mode == EasingMode::kIn) return back_in(t, b, c, d, p.back);
      if (mode == EasingMode::kOut) return back_out(t, b, c, d, p.back);
      return back_in_out(t, b, c, d, p.back);
    case EasingFunction::kBounce:
      if (mode == EasingMode::kIn) return bounce_in(t, b, c, d);
      if (mode == EasingMode::kOut) return bounce_out(t, b, c, d);
      return bounce_in_out(t, b, c, d);
    case EasingFunction::kElastic:
      if (mode == EasingMode::kIn) return elastic_in(t, b, c, d, p.amplitude, p.period);
      if (mode == EasingMode::kOut) return elastic_out(t, b, c, d, p.amplitude, p.period);
      return elastic_in_out(t, b, c, d, p.amplitude, p.period);
  }
  return b;
}

std::string_view to_string(EasingFunction function) noexcept {
  return kFunctionNames[static_cast<std::size_t>(function)];
}

std::string_view to_string(EasingMode mode) noexcept {
  return kModeNames[static_cast<std::size_t>(mode)];
}

core::Result<EasingFunction> parse_easing_function(std::string_view name) {
  for (std::size_t i = 0; i < kFunctionNames.size(); ++i) {
    if (kFunctionNames[i] == name) return static_cast<EasingFunction>(i);
  }
  return core::parse_error(
      fmt::format("unknown easing '{}'; use one of sine, quad, cubic, quart, quint, "
                  "expo, circ, back, bounce, elastic",
                  name));
}

core::Result<EasingMode> parse_easing_mode(std::string_view name) {
  for (std::size_t i = 0; i < kModeNames.size(); ++i) {
    if (kModeNames[i] == name) return static_cast<EasingMode>(i);
  }
  return core::parse_error(
      fmt::format("unknown easing mode '{}'; use auto, ease_in, ease_out or ease_in_out", name));
}

}  // namespace kinema::curve
