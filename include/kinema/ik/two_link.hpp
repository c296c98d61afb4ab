#pragma once
/// @file
/// Analytic inverse kinematics of the planar two-link arm, as the lecture derives it: link 1 of
/// length L1 turns by θ1 about the origin (from the +x axis, counter-clockwise), link 2 of length
/// L2 by θ2 relative to link 1, so the end reaches
///   (X, Y) = (L1 cos θ1 + L2 cos(θ1 + θ2), L1 sin θ1 + L2 sin(θ1 + θ2)).
/// A target at distance r = √(X² + Y²) is reachable when |L1 − L2| ≤ r ≤ L1 + L2. The law of
/// cosines gives cos θ2 = (X² + Y² − L1² − L2²) / (2 L1 L2) (the lecture's slide writes
/// (X² + Y²)^{1/2} here, which is wrong), and θ1 = θ_T − atan2(L2 sin θ2, L1 + L2 cos θ2) with
/// θ_T = atan2(Y, X) (the slide's arccos loses the sign of Y). Two solutions, mirror images about
/// the line to the target, exist strictly inside; one on either boundary circle.
#include <array>
#include <cstddef>

#include "kinema/math/types.hpp"

namespace kinema::ik {

/// Where a target lies relative to the annulus the arm can reach.
enum class TwoLinkClass {
  kReachable,    ///< Strictly inside the annulus: two solutions.
  kBoundary,     ///< On the outer (stretched) or inner (folded) circle: one solution.
  kUnreachable,  ///< Too far (r > L1 + L2) or too near (r < |L1 − L2|): none; see `closest`.
};

/// One arm pose, in radians.
struct TwoLinkAngles {
  double theta1 = 0.0;  ///< Link 1 from the +x axis, counter-clockwise.
  double theta2 = 0.0;  ///< Link 2 relative to link 1, in (−π, π].
};

/// The answer for one target.
struct TwoLinkResult {
  TwoLinkClass classification = TwoLinkClass::kUnreachable;
  /// `count` solutions: for kReachable, first θ2 > 0 (the elbow clockwise of the line to the
  /// target, the lecture's θ2 = 180° − arccos(…) solution) then its mirror θ2 < 0; one for
  /// kBoundary.
  std::array<TwoLinkAngles, 2> solutions{};
  std::size_t count = 0;
  /// The pose whose end is nearest the target: the first solution when one exists, else the arm
  /// stretched (too far) or folded (too near) towards the target.
  TwoLinkAngles closest{};
  /// Where `closest` puts the end (same units as the lengths) and its distance from the target
  /// (0 up to rounding when reachable).
  math::Vec2 closest_point = math::Vec2::Zero();
  double closest_distance = 0.0;
};

/// The end point (X, Y) of the arm at `angles`: the forward kinematics the solutions satisfy.
[[nodiscard]] math::Vec2 two_link_end(double l1, double l2, const TwoLinkAngles& angles) noexcept;

/// Solves the planar two-link arm for `target` (same length unit as l1 and l2). A target within
/// `boundary_tolerance` (relative to L1 + L2) of either circle counts as on it. A target at the
/// origin with L1 = L2 is on the inner circle: every θ1 reaches it; θ1 = 0 is returned.
/// Preconditions (KINEMA_ASSERT): l1 > 0, l2 > 0, all inputs finite. O(1), no allocation.
[[nodiscard]] TwoLinkResult solve_two_link(double l1, double l2, const math::Vec2& target,
                                           double boundary_tolerance = 1e-12);

}  // namespace kinema::ik
