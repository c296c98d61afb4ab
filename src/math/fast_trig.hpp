#pragma once
// Polynomial sin/cos/atan on the small ranges slerp needs, without libm calls. Internal to math.
// Taylor polynomials after range reduction; the term counts set the error (see the tests in
// tests/math/fast_trig_test.cpp, which measure them against libm on dense grids).

#include <array>
#include <numbers>

namespace kinema::math::detail {

struct SinCos {
  double sin;
  double cos;
};

template <int kTerms>
struct TrigCoefficients {
  // sin y = y Σ odd[n] y^{2n},  cos y = Σ even[n] y^{2n},  atan z = z Σ atan[n] z^{2n}.
  std::array<double, kTerms> odd{};
  std::array<double, kTerms> even{};
  std::array<double, kTerms> atan{};
  constexpr TrigCoefficients() {
    double factorial = 1.0;  // (2n)!
    for (int n = 0; n < kTerms; ++n) {
      if (n > 0) factorial *= static_cast<double>((2 * n - 1) * (2 * n));
      const double sign = (n % 2 == 0) ? 1.0 : -1.0;
      even[n] = sign / factorial;
      odd[n] = sign / (factorial * static_cast<double>(2 * n + 1));
      atan[n] = sign / static_cast<double>(2 * n + 1);
    }
  }
};

// sin and cos of x in [0, π/2] (a little outside is fine). Reduced to [0, π/4] by the complement
// z = π/2 − x for x > π/4, so that sin 0 = 0 and cos 0 = 1 exactly (slerp's endpoints are exact).
// kTerms = 9: error ≤ 4e-16; kTerms = 6: error ≤ 2e-10.
template <int kTerms>
inline SinCos sincos_half_pi(double x) noexcept {
  static constexpr TrigCoefficients<kTerms> kC{};
  constexpr double kQuarterPi = 0.25 * std::numbers::pi;
  constexpr double kHalfPi = 0.5 * std::numbers::pi;
  const bool complement = x > kQuarterPi;
  const double y = complement ? kHalfPi - x : x;
  const double y2 = y * y;
  double s = kC.odd[kTerms - 1];
  double c = kC.even[kTerms - 1];
  for (int n = kTerms - 2; n >= 0; --n) {
    s = s * y2 + kC.odd[n];
    c = c * y2 + kC.even[n];
  }
  s *= y;
  return complement ? SinCos{c, s} : SinCos{s, c};
}

// atan2(y, x) for x ≥ 0, y ≥ 0, not both 0; result in [0, π/2]. Reduces to |z| ≤ tan(π/16) with
// atan z = kπ/8 + atan((z − c_k)/(1 + z c_k)), c_k = tan(kπ/8).
// kTerms = 12: error ≤ 5e-16; kTerms = 6: error ≤ 2e-9.
template <int kTerms>
inline double atan2_first_quadrant(double y, double x) noexcept {
  static constexpr TrigCoefficients<kTerms> kC{};
  constexpr double kPi8 = std::numbers::pi / 8.0;
  constexpr double kTan1 = 0.41421356237309504880;  // tan(π/8)
  constexpr double kTan1Of16 = 0.19891236737965800691;  // tan(π/16)
  constexpr double kTan3Of16 = 0.66817863791929891999;  // tan(3π/16)
  const bool swapped = y > x;
  const double num = swapped ? x : y;
  const double den = swapped ? y : x;
  double z = num / den;  // [0, 1]
  double base = 0.0;
  if (z > kTan3Of16) {
    z = (z - 1.0) / (z + 1.0);
    base = 2.0 * kPi8;
  } else if (z > kTan1Of16) {
    z = (z - kTan1) / (1.0 + z * kTan1);
    base = kPi8;
  }
  const double z2 = z * z;
  double p = kC.atan[kTerms - 1];
  for (int n = kTerms - 2; n >= 0; --n) p = p * z2 + kC.atan[n];
  const double angle = base + z * p;
  return swapped ? 0.5 * std::numbers::pi - angle : angle;
}

}  // namespace kinema::math::detail
