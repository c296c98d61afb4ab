#pragma once
/// @file
/// The scalar functions an OpenSim model uses to drive a joint axis (or a coupled coordinate) from
/// one coordinate value: Constant, LinearFunction, SimmSpline, NaturalCubicSpline,
/// PiecewiseLinearFunction, PolynomialFunction, each optionally wrapped in a MultiplierFunction.
/// Each has a value and an analytic first derivative (for the Jacobians of marker IK).
///
/// Semantics (as OpenSim 4 evaluates them):
/// - LinearFunction: coefficients (slope, intercept): f(x) = slope · x + intercept.
/// - PolynomialFunction: coefficients in decreasing powers: f(x) = c0 xⁿ + c1 xⁿ⁻¹ + … + cn.
/// - SimmSpline and NaturalCubicSpline: OpenSim computes both with the same algorithm, the cubic
///   spline of Forsythe, Malcolm and Moler (1977, "Computer Methods for Mathematical
///   Computations", routine SPLINE): interpolating, C², its end conditions matching the third
///   derivative of the cubic through the first (last) four knots, so that a cubic is reproduced
///   exactly (the name "natural" notwithstanding: the second derivative at the ends is not 0).
///   Three knots: the end third derivatives are 0 there; two knots: the straight line.
///   Outside [x0, xn]: the tangent line at the end knot.
/// - PiecewiseLinearFunction: linear interpolation; outside, the end segment's line continued.
/// - MultiplierFunction: scale · f(x); nested multipliers multiply.
/// Angles are radians, lengths metres (the model's units).
#include <cstdint>
#include <string_view>
#include <variant>
#include <vector>

#include "kinema/core/result.hpp"

namespace kinema::skeleton {

/// f(x) = value.
struct OsimConstant {
  double value = 0.0;
};
/// f(x) = slope · x + intercept (OpenSim's coefficients "slope intercept").
struct OsimLinear {
  double slope = 1.0;
  double intercept = 0.0;
};
/// Which OpenSim element a cubic spline was read from (they evaluate alike).
enum class OsimSplineKind : std::uint8_t { kSimmSpline, kNaturalCubicSpline };
/// A cubic spline through (x[i], y[i]): on [x[i], x[i+1]], with t = x − x[i],
/// f = y[i] + t (b[i] + t (c[i] + t d[i])). Made by make_osim_spline (b, c, d are derived).
struct OsimSpline {
  OsimSplineKind kind = OsimSplineKind::kSimmSpline;
  std::vector<double> x{};  ///< Knots, strictly increasing.
  std::vector<double> y{};
  std::vector<double> b{};  ///< Slope at each knot.
  std::vector<double> c{};  ///< Half the second derivative at each knot.
  std::vector<double> d{};  ///< A sixth of the third derivative on each interval.
};
/// Linear interpolation through (x[i], y[i]) (x strictly increasing, ≥ 2 knots).
struct OsimPiecewiseLinear {
  std::vector<double> x{};
  std::vector<double> y{};
};
/// f(x) = c[0] xⁿ + … + c[n] (decreasing powers; at least one coefficient).
struct OsimPolynomial {
  std::vector<double> coefficients{};
};

/// The closed set of function shapes.
using OsimFunctionShape =
    std::variant<OsimConstant, OsimLinear, OsimSpline, OsimPiecewiseLinear, OsimPolynomial>;

/// A function of one coordinate: scale · shape(x). `multiplier` records that the file wrapped the
/// shape in a MultiplierFunction (so a writer can put it back); scale is 1 otherwise.
struct OsimFunction {
  OsimFunctionShape shape{OsimConstant{}};
  double scale = 1.0;
  bool multiplier = false;
};

/// The spline of Forsythe, Malcolm and Moler through (x, y) (see the file comment). Fails with
/// kInvalidArgument when the sizes differ, there are fewer than 2 knots, a value is not finite or
/// x is not strictly increasing. O(n).
[[nodiscard]] core::Result<OsimSpline> make_osim_spline(std::vector<double> x,
                                                        std::vector<double> y, OsimSplineKind kind);
/// Checks a piecewise-linear function's knots (as make_osim_spline does).
[[nodiscard]] core::Result<OsimPiecewiseLinear> make_osim_piecewise_linear(std::vector<double> x,
                                                                           std::vector<double> y);

/// The value f(x). Preconditions: the shape was made by the factories above (or is a constant,
/// linear or non-empty polynomial). O(log n) for the knot functions, no allocation.
[[nodiscard]] double value(const OsimFunction& f, double x) noexcept;
/// The analytic derivative df/dx at x (the one-sided slope at a piecewise-linear knot: that of the
/// interval to its right, the last interval's at the last knot).
[[nodiscard]] double derivative(const OsimFunction& f, double x) noexcept;

/// OpenSim's element name of the shape: "Constant", "LinearFunction", "SimmSpline",
/// "NaturalCubicSpline", "PiecewiseLinearFunction", "PolynomialFunction".
[[nodiscard]] std::string_view osim_function_name(const OsimFunction& f) noexcept;

}  // namespace kinema::skeleton
