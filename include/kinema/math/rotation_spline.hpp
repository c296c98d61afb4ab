#pragma once
/// @file
/// Smooth rotation curves through any number of timed key orientations.
///
/// Both kinds are built from Kim, Kim & Shin's cumulative basis construction (SIGGRAPH 1995, "A
/// general construction scheme for unit quaternion curves with simple high order derivatives"):
/// q(t) = c₀ Π_j exp(Ω_j B̃_j(t)), with Ω_j = log(c_{j−1}⁻¹ c_j) and B̃_j the cumulative basis. The
/// curve is unit everywhere and as smooth as the basis.
/// - kC1Hermite: one cubic Bézier segment per key interval; key angular velocities estimated from
///   the neighbours (Catmull-Rom style, time-weighted), so angular velocity is continuous (C¹).
/// - kC2BSpline: a cubic B-spline on the key times (non-uniform knots) whose control quaternions
///   are solved so the curve passes through every key; angular acceleration is continuous (C²).
///   Natural-like ends (control points reflected). Solved by fixed-point iteration.

#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::math {

enum class RotationSplineKind { kC1Hermite, kC2BSpline };

struct RotationSplineOptions {
  RotationSplineKind kind = RotationSplineKind::kC2BSpline;
  int max_iterations = 200;  ///< kC2BSpline: fixed-point iterations for interpolation.
  double tolerance =
      1e-14;  ///< kC2BSpline: stop when every key is matched within this angle (rad).
};

/// An immutable rotation curve. Evaluate with evaluate(); outside [front time, back time] the end
/// orientation is held.
class RotationSpline {
 public:
  /// Builds the spline. Fails (kInvalidArgument) when fewer than 2 keys, sizes differ, times are
  /// not finite and strictly increasing, or a key is zero/non-finite; (kNumerical) when the C²
  /// interpolation does not converge (keys more than ~π apart within one interval).
  /// Keys are normalised and sign-aligned first.
  [[nodiscard]] static core::Result<RotationSpline> build(
      std::span<const double> times_s, std::span<const Quat> keys,
      const RotationSplineOptions& options = {});

  /// Orientation at time t (seconds). Cost O(log keys).
  [[nodiscard]] Quat evaluate(double t) const noexcept;
  /// Angular velocity (rad/s) at t in the world frame, by a central difference of evaluate().
  [[nodiscard]] Vec3 angular_velocity_world(double t) const noexcept;
  /// Worst key mismatch (radians) after building; 0 for kC1Hermite up to rounding.
  [[nodiscard]] double key_error() const noexcept { return key_error_; }
  [[nodiscard]] RotationSplineKind kind() const noexcept { return kind_; }
  [[nodiscard]] double front_time() const noexcept { return times_.front(); }
  [[nodiscard]] double back_time() const noexcept { return times_.back(); }

 private:
  RotationSpline() = default;
  [[nodiscard]] Quat evaluate_hermite(std::size_t segment, double t) const noexcept;
  [[nodiscard]] Quat evaluate_bspline(std::size_t segment, double t) const noexcept;

  RotationSplineKind kind_ = RotationSplineKind::kC2BSpline;
  std::vector<double> times_;  // key times
  std::vector<double> knots_;  // kC2BSpline: padded knot vector
  std::vector<Quat> control_;  // Hermite: 3 per segment + 1; B-spline: keys + 2
  std::vector<Vec3> omega_;    // per-segment/control log differences (vector part)
  double key_error_ = 0.0;
};

}  // namespace kinema::math
