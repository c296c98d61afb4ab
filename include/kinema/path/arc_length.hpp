#pragma once
/// @file
/// Arc length of a curve and its inverse: s(u) by adaptive Gauss–Legendre integration of |P′(u)|,
/// u(s) by a table search and guarded Newton steps, and constant-speed sampling.

#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/path/curve.hpp"

namespace kinema::path {

struct ArcLengthOptions {
  /// Relative accuracy of every length: |error| ≤ tolerance × total length (≥ 1e-15).
  double tolerance = 1e-12;
  /// Deepest bisection of one interval before it is accepted anyway (reported).
  int max_depth = 30;
};

/// The arc-length table of a curve (the curve is copied; it is cheap).
class ArcLength {
 public:
  /// Integrates |P′| over every smooth piece of the curve (between its breaks), bisecting until
  /// 7-point Gauss–Legendre on an interval and on its two halves agree within the tolerance's
  /// share for that interval. Fails (kInvalidArgument) on a tolerance outside [1e-15, 1), and
  /// (kNumerical) when an interval still disagrees after max_depth bisections, or the table would
  /// pass 65,536 intervals (a speed that is not smooth inside a piece, or extreme NURBS weights).
  /// Cost: a few hundred curve evaluations per smooth piece; bounded by the interval cap.
  [[nodiscard]] static core::Result<ArcLength> build(const Curve& curve,
                                                     const ArcLengthOptions& options = {});

  [[nodiscard]] const Curve& curve() const noexcept { return curve_; }
  /// Total length (curve units).
  [[nodiscard]] double total() const noexcept { return lengths_.back(); }
  /// s(u): length from u_min to u (u clamped to the domain).
  [[nodiscard]] double length_at(double u) const noexcept;
  /// u(s): the parameter at arc length s (clamped to [0, total]); where the speed vanishes over an
  /// interval, the smallest such u. Accuracy: |length_at(u(s)) − s| ≤ tolerance × total.
  [[nodiscard]] double parameter_at(double s) const noexcept;
  /// n ≥ 2 parameters at equal arc-length steps from u_min to u_max (constant-speed sampling).
  [[nodiscard]] std::vector<double> uniform_parameters(std::size_t n) const;
  /// The table: interval ends in u and the cumulative lengths there.
  [[nodiscard]] std::span<const double> table_parameters() const noexcept { return parameters_; }
  [[nodiscard]] std::span<const double> table_lengths() const noexcept { return lengths_; }

 private:
  explicit ArcLength(Curve curve) : curve_(std::move(curve)) {}
  [[nodiscard]] double speed(double u) const noexcept { return curve_.evaluate(u).d1.norm(); }
  [[nodiscard]] double integrate(double a, double b) const noexcept;  // one 7-point rule
  Curve curve_;
  std::vector<double> parameters_;
  std::vector<double> lengths_;
  double tolerance_ = 1e-12;
};

}  // namespace kinema::path
