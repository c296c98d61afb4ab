#pragma once
/// @file
/// Polynomial sine/cosine and arctangent without libm calls, for the rotation kernels (slerp,
/// Euler conversion). Internal (namespace detail): inline so that the kernels inline like Eigen's.
///
/// Why: glibc's sin, cos and atan2 handle every argument (huge ones, errno) and cost 15–40 ns;
/// rotation code only needs moderate arguments. These reduce the range, then evaluate Taylor
/// polynomials whose term counts are chosen for ≤ 1 ulp-level truncation; branch-free where the
/// branch would be unpredictable. Measured against long double libm in
/// tests/math/fast_math_test.cpp: sincos ≤ 4.5e-16 absolute for |x| ≤ 1e5 (libm beyond), atan2
/// ≤ 4.5e-16.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>

namespace kinema::math::detail {

struct SinCos {
  double sin;
  double cos;
};

template <int kTerms>
struct AtanCoefficients {
  // atan z = z Σ atan[n] z^{2n}.
  std::array<double, kTerms> atan{};
  constexpr AtanCoefficients() {
    for (int n = 0; n < kTerms; ++n)
      atan[n] = ((n % 2 == 0) ? 1.0 : -1.0) / static_cast<double>(2 * n + 1);
  }
};

/// atan(num/den) for 0 ≤ num ≤ den, den > 0; result in [0, π/4]. Reduces about the nearest of
/// c_k = (k + ½)/8: atan z = atan c_k + atan((num − c_k den)/(den + c_k num)), |reduced| ≤ 1/16.
/// kTerms = 7: error ≤ 2e-16; kTerms = 4: error ≤ 2e-10.
template <int kTerms = 7>
[[nodiscard]] inline double atan_ratio(double num, double den) noexcept {
  static constexpr AtanCoefficients<kTerms> kC{};
  static constexpr std::array<double, 8> kAtanCentre{
      0.0624188099959573484747, 0.18534794999569476488,  0.302884868374971405567,
      0.412410441597387306893,  0.512389460310737706651, 0.602287346134964181668,
      0.682316554874748078252,  0.75315128096219438955};
  int k = 0;
  for (int j = 1; j < 8; ++j) k += num > den * (0.125 * j) ? 1 : 0;
  const double c = 0.125 * k + 0.0625;
  const double z = (num - c * den) / (den + c * num);
  const double z2 = z * z;
  double p = kC.atan[kTerms - 1];
  for (int n = kTerms - 2; n >= 0; --n) p = p * z2 + kC.atan[n];
  return kAtanCentre[static_cast<std::size_t>(k)] + z * p;
}

/// atan2(y, x) with std::atan2's quadrants and signed zeros; NaN, infinite or (0, 0) arguments
/// go to libm.
template <int kTerms = 7>
[[nodiscard]] inline double atan2(double y, double x) noexcept {
  const double ax = std::abs(x);
  const double ay = std::abs(y);
  const bool swap = ay > ax;
  const double num = swap ? ax : ay;
  const double den = swap ? ay : ax;
  if (!(den > 0.0 && den <= 1.7976931348623157e308)) [[unlikely]] {
    return std::atan2(y, x);
  }
  double a = atan_ratio<kTerms>(num, den);
  a = swap ? 0.5 * std::numbers::pi - a : a;
  a = std::signbit(x) ? std::numbers::pi - a : a;
  return std::copysign(a, y);
}

// ---------------------------------------------------------------------------------------------
// Table-driven kernels for angles in [0, π/2] (slerp). Short polynomials around the nearest of
// k·π/128: fewer operations and a shorter dependency chain than one long polynomial.

/// sin and cos of k·π/128 for k = 0 … 64, computed at compile time (Taylor series about 0 or π/2,
/// 30 terms, error ≤ 2 ulp).
struct QuarterTurnTable {
  std::array<double, 65> sin{};
  std::array<double, 65> cos{};
  static constexpr double series_sin(double x) {
    double term = x, sum = x;
    for (int n = 1; n < 15; ++n) {
      term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
      sum += term;
    }
    return sum;
  }
  static constexpr double series_cos(double x) {
    double term = 1.0, sum = 1.0;
    for (int n = 1; n < 15; ++n) {
      term *= -x * x / static_cast<double>((2 * n - 1) * (2 * n));
      sum += term;
    }
    return sum;
  }
  constexpr QuarterTurnTable() {
    for (int k = 0; k <= 64; ++k) {
      // Small arguments directly; above π/4 through the complement, so both stay accurate.
      if (k <= 32) {
        const double x = std::numbers::pi * k / 128.0;
        sin[k] = series_sin(x);
        cos[k] = series_cos(x);
      } else {
        const double y = std::numbers::pi * (64 - k) / 128.0;
        sin[k] = series_cos(y);
        cos[k] = series_sin(y);
      }
    }
  }
};
inline constexpr QuarterTurnTable kQuarterTurn{};
inline constexpr double kStepHi = 1.57079632673412561417e+00 / 64.0;  // π/128, 33 bits
inline constexpr double kStepLo = 6.07710050650619224932e-11 / 64.0;  // π/128 − kStepHi

/// sin and cos of x in [0, π/2] (|error| ≤ 3e-16).
[[nodiscard]] inline SinCos sincos_quarter_turn(double x) noexcept {
  const int k = static_cast<int>(x * (128.0 / std::numbers::pi) + 0.5);
  const double r = (x - k * kStepHi) - k * kStepLo;  // |r| ≤ π/256
  const double r2 = r * r;
  const double r4 = r2 * r2;
  const double sin_r = r - r * (r2 * (1.0 / 6.0) - r4 * (1.0 / 120.0));
  const double cos_r = (1.0 - r2 * 0.5) + r4 * ((1.0 / 24.0) - r2 * (1.0 / 720.0));
  const double s = kQuarterTurn.sin[static_cast<std::size_t>(k)];
  const double c = kQuarterTurn.cos[static_cast<std::size_t>(k)];
  return {s * cos_r + c * sin_r, c * cos_r - s * sin_r};
}

/// For v = sin²φ in [0, ½] (φ in [0, π/4]) quantised to 1/2048, the index k of the table angle
/// k·π/128 nearest φ (|φ − k·π/128| ≤ 0.024). Lets the table be read from a squared norm, before
/// the square root is known. Built at compile time from the table's own sines.
struct AngleIndexBySinSquared {
  static constexpr int kBins = 2048;
  std::array<std::uint8_t, kBins / 2 + 1> index{};
  constexpr AngleIndexBySinSquared() {
    std::array<double, 33> threshold{};  // sin² of the midpoints between table angles
    for (int j = 0; j < 33; ++j) {
      const double x = QuarterTurnTable::series_sin(std::numbers::pi * (j + 0.5) / 128.0);
      threshold[j] = x * x;
    }
    for (int i = 0; i <= kBins / 2; ++i) {
      const double v = (i + 0.5) / kBins;
      int k = 0;
      while (k < 32 && threshold[k] < v) ++k;
      index[i] = static_cast<std::uint8_t>(k);
    }
  }
};
inline constexpr AngleIndexBySinSquared kAngleIndex{};

/// The angle θ = atan2(s, d) in [0, π/2] of the first-quadrant point (d, s) with s² + d² = 1, as
/// k·π/128 + δ with |δ| ≤ 0.025. `s_squared` is s² as the caller computed it (a squared norm):
/// the table index comes from it without waiting for the square root. δ is asin of
/// sin(θ − k·π/128), so no division, and a relative deviation ε of the norm from 1 changes θ by
/// only ~ε·|δ|. Split so that callers can start table work on k before δ is known.
/// |error of θ| ≤ 3e-16.
struct SplitAngle {
  int k;
  double delta;
};

[[nodiscard]] inline SplitAngle split_angle_of_unit(double s, double d, double s_squared) noexcept {
  // Which of s and d is smaller decides the folding; it is a coin toss for random inputs, so
  // everything is min/max and arithmetic rather than branches.
  const double v = std::min(s_squared, d * d);  // sin² of the angle folded into [0, π/4]
  const int swap = s_squared > d * d ? 1 : 0;
  const int bin = std::min(static_cast<int>(v * AngleIndexBySinSquared::kBins),
                           AngleIndexBySinSquared::kBins / 2);
  const int k = kAngleIndex.index[static_cast<std::size_t>(bin)];
  const double m = std::min(s, d);
  const double big = std::max(s, d);
  const double u = m * kQuarterTurn.cos[static_cast<std::size_t>(k)] -
                   big * kQuarterTurn.sin[static_cast<std::size_t>(k)];  // sin δ
  const double u2 = u * u;
  const double u4 = u2 * u2;
  const double delta = u * ((1.0 + u2 * (1.0 / 6.0)) +
                            u4 * (((3.0 / 40.0) + u2 * (5.0 / 112.0)) + u4 * (35.0 / 1152.0)));
  // θ = π/2 − φ when swapped: (64 − k)·π/128 − δ.
  return {k + swap * (64 - 2 * k), delta * (1.0 - 2.0 * swap)};
}

/// sin and cos of t·θ for t in [0, 1] and θ = k·π/128 + δ in [0, π/2], without forming t·θ
/// first: the table index round(t·k) is known before δ is. |error| ≤ 4e-16.
[[nodiscard]] inline SinCos sincos_of_scaled_angle(double t, SplitAngle angle) noexcept {
  const double tk = t * angle.k;
  const int k2 = static_cast<int>(tk + 0.5);
  const double g = tk - k2;                                        // [−½, ½]
  const double r = (g * kStepHi + t * angle.delta) + g * kStepLo;  // |r| ≤ 0.04
  const double r2 = r * r;
  const double r4 = r2 * r2;
  // |r| ≤ 0.04: sin to r⁷ and cos to r⁸ leave < 1e-18.
  const double sin_r = r - r * ((r2 * (1.0 / 6.0) - r4 * (1.0 / 120.0)) + r4 * r2 * (1.0 / 5040.0));
  const double cos_r =
      (1.0 - r2 * 0.5) + r4 * (((1.0 / 24.0) - r2 * (1.0 / 720.0)) + r4 * (1.0 / 40320.0));
  const double s = kQuarterTurn.sin[static_cast<std::size_t>(k2)];
  const double c = kQuarterTurn.cos[static_cast<std::size_t>(k2)];
  return {s * cos_r + c * sin_r, c * cos_r - s * sin_r};
}

/// sin and cos of any finite x: Cody–Waite reduction by π/2 (fdlibm's split constants, exact for
/// |x| ≤ 1e5), then the table kernel on |r| ≤ π/4. Larger or non-finite x go to libm.
/// |error| ≤ 4e-16.
[[nodiscard]] inline SinCos sincos(double x) noexcept {
  const double ax = std::abs(x);
  if (ax <= 0.5 * std::numbers::pi) [[likely]] {  // half-angles of angles in [−π, π]: no reduction
    const SinCos p = sincos_quarter_turn(ax);
    return {std::copysign(p.sin, x), p.cos};
  }
  if (!(ax <= 1e5)) [[unlikely]] {
    return {std::sin(x), std::cos(x)};
  }
  constexpr double kTwoOverPi = 2.0 / std::numbers::pi;
  constexpr double kPio2Hi = 1.57079632673412561417e+00;  // first 33 bits of π/2
  constexpr double kPio2Lo = 6.07710050650619224932e-11;  // π/2 − kPio2Hi
  const double k = std::nearbyint(x * kTwoOverPi);
  const double r = (x - k * kPio2Hi) - k * kPio2Lo;
  const auto quadrant = static_cast<std::int64_t>(k) & 3;
  const SinCos p = sincos_quarter_turn(std::abs(r));
  const double sin_r = std::copysign(p.sin, r);
  const bool swap = (quadrant & 1) != 0;
  const double s = swap ? p.cos : sin_r;
  const double c = swap ? sin_r : p.cos;
  return {(quadrant & 2) != 0 ? -s : s, ((quadrant + 1) & 2) != 0 ? -c : c};
}

}  // namespace kinema::math::detail
