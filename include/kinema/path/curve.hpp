#pragma once
/// @file
/// Space curves for paths: polylines, piecewise cubic Bézier, Catmull-Rom (uniform, centripetal,
/// chordal), Hermite, uniform cubic B-splines and NURBS of any degree (exact circles and arcs),
/// with the position and its first three derivatives with respect to the curve parameter u, all
/// computed analytically.
///
/// Parameter domains: polyline, Bézier, Catmull-Rom and Hermite curves run over u ∈ [0, segments]
/// (segment i is [i, i + 1]); B-splines and NURBS over their knot domain [knots[p], knots[m − p]].
/// Points are in the caller's frame and unit (metres by convention); derivatives are per unit u.

#include <cstddef>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::path {

/// Position and derivatives at one parameter.
struct CurvePoint {
  math::Vec3 position = math::Vec3::Zero();
  math::Vec3 d1 = math::Vec3::Zero();  ///< dP/du
  math::Vec3 d2 = math::Vec3::Zero();  ///< d²P/du²
  math::Vec3 d3 = math::Vec3::Zero();  ///< d³P/du³
};

/// Knot spacing of Catmull-Rom curves (Yuksel, Schaefer & Keyser 2011): Δτ = |ΔP|^α.
enum class CatmullRomKind {
  kUniform,      ///< α = 0: the classic spline; may cusp or self-intersect on uneven points.
  kCentripetal,  ///< α = ½: no cusps or self-intersections within a segment.
  kChordal,      ///< α = 1: knot spacing = chord length.
};

/// "uniform", "centripetal", "chordal" (the path file's names).
[[nodiscard]] std::string_view to_string(CatmullRomKind kind) noexcept;
/// The inverse of to_string(CatmullRomKind); fails with kParse listing the names.
[[nodiscard]] core::Result<CatmullRomKind> parse_catmull_rom_kind(std::string_view name);

/// What a curve was made from.
enum class CurveType { kPolyline, kBezier, kCatmullRom, kHermite, kBSpline, kNurbs, kHelix };

/// An immutable curve. Cheap to copy.
class Curve {
 public:
  /// Straight segments through `points` (≥ 2). d2 = d3 = 0; d1 jumps at the vertices (the value
  /// at a vertex is the following segment's).
  [[nodiscard]] static core::Result<Curve> polyline(std::vector<math::Vec3> points);
  /// Piecewise cubic Bézier: control points P0 C1 C2 P1 C1 C2 P2 … (3n + 1 of them, n ≥ 1).
  [[nodiscard]] static core::Result<Curve> bezier(std::vector<math::Vec3> control);
  /// Catmull-Rom through `points` (≥ 2). Open curves get end tangents by reflecting the second
  /// point (P₋₁ = 2P₀ − P₁); closed ones wrap around (the last segment joins the last point to the
  /// first). Consecutive equal points are rejected (no direction).
  [[nodiscard]] static core::Result<Curve> catmull_rom(std::vector<math::Vec3> points,
                                                       CatmullRomKind kind, bool closed = false);
  /// Cubic Hermite through `points` with the given tangents (dP/du per segment, same count, ≥ 2).
  [[nodiscard]] static core::Result<Curve> hermite(std::vector<math::Vec3> points,
                                                   std::vector<math::Vec3> tangents);
  /// Uniform cubic B-spline with control polygon `control` (≥ 4 open; ≥ 3 closed, wrapping).
  /// Approximates its control points; C² everywhere. Domain [0, segments].
  [[nodiscard]] static core::Result<Curve> bspline(std::vector<math::Vec3> control,
                                                   bool closed = false);
  /// NURBS of `degree` ≥ 1 with `control` points, positive `weights` (same count) and a
  /// non-decreasing knot vector of control.size() + degree + 1 values whose inner multiplicities
  /// are ≤ degree. Evaluated by Piegl & Tiller's basis-derivative algorithm (A2.3) and the rational
  /// quotient rule (A4.2).
  [[nodiscard]] static core::Result<Curve> nurbs(int degree, std::vector<math::Vec3> control,
                                                 std::vector<double> weights,
                                                 std::vector<double> knots);
  /// An exact circular arc as a quadratic NURBS: centre, radius, the plane's two unit axes
  /// (x_axis ⟂ y_axis; the arc starts at centre + radius·x_axis and turns towards y_axis) and the
  /// swept angle in (0, 2π] (radians), in ≤ 90° pieces.
  [[nodiscard]] static core::Result<Curve> arc(const math::Vec3& centre, double radius,
                                               const math::Vec3& x_axis, const math::Vec3& y_axis,
                                               double angle);

  /// A circular helix, exactly: P(u) = centre + radius (cos u · x_axis + sin u · y_axis)
  /// + (pitch / 2π) u · (x_axis × y_axis) for u ∈ [0, angle] (radians turned; pitch = rise per
  /// full turn, metres, any sign, 0 for a circle). Curvature r / (r² + c²) and torsion c / (r² +
  /// c²) with c = pitch / 2π, both constant. Errors: radius ≤ 0, angle ≤ 0, axes not orthonormal.
  [[nodiscard]] static core::Result<Curve> helix(const math::Vec3& centre, double radius,
                                                 const math::Vec3& x_axis, const math::Vec3& y_axis,
                                                 double pitch, double angle);

  [[nodiscard]] CurveType type() const noexcept;
  [[nodiscard]] double u_min() const noexcept;
  [[nodiscard]] double u_max() const noexcept;
  /// Parameters where the curve is only C⁰/C¹ by construction (segment joins, inner knots),
  /// inside the domain, in increasing order.
  [[nodiscard]] std::span<const double> breaks() const noexcept;

  /// Position and derivatives at u (clamped to the domain). O(log segments); no allocation for
  /// piecewise cubics and NURBS of degree ≤ 7.
  [[nodiscard]] CurvePoint evaluate(double u) const noexcept;
  [[nodiscard]] math::Vec3 position(double u) const noexcept { return evaluate(u).position; }

  struct Impl;

 private:
  explicit Curve(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<const Impl> impl_;
};

}  // namespace kinema::path
