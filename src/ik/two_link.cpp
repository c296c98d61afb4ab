#include "kinema/ik/two_link.hpp"

#include <algorithm>
#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/math/types.hpp"

namespace kinema::ik {
namespace {

// Into (−π, π].
double wrap(double angle) noexcept {
  angle = std::remainder(angle, 2.0 * math::kPi);
  return angle <= -math::kPi ? angle + 2.0 * math::kPi : angle;
}

}  // namespace

math::Vec2 two_link_end(double l1, double l2, const TwoLinkAngles& angles) noexcept {
  const double a12 = angles.theta1 + angles.theta2;
  return {l1 * std::cos(angles.theta1) + l2 * std::cos(a12),
          l1 * std::sin(angles.theta1) + l2 * std::sin(a12)};
}

TwoLinkResult solve_two_link(double l1, double l2, const math::Vec2& target,
                             double boundary_tolerance) {
  KINEMA_ASSERT(std::isfinite(l1) && std::isfinite(l2) && l1 > 0.0 && l2 > 0.0,
                "solve_two_link: link lengths must be finite and positive");
  KINEMA_ASSERT(
      target.allFinite() && std::isfinite(boundary_tolerance) && boundary_tolerance >= 0.0,
      "solve_two_link: target and tolerance must be finite");
  TwoLinkResult result;
  const double r = target.norm();
  const double outer = l1 + l2;
  const double inner = std::abs(l1 - l2);
  const double tolerance = boundary_tolerance * outer;
  const double theta_t = std::atan2(target.y(), target.x());
  auto set_closest = [&](const TwoLinkAngles& angles) {
    result.closest = angles;
    result.closest_point = two_link_end(l1, l2, angles);
    result.closest_distance = (result.closest_point - target).norm();
  };
  const TwoLinkAngles stretched{wrap(theta_t), 0.0};
  // Folded: the end lies on the line to the target at distance |L1 − L2|, on link 1's side when
  // L1 ≥ L2 and on the opposite side otherwise.
  const TwoLinkAngles folded{wrap(l1 >= l2 ? theta_t : theta_t + math::kPi), math::kPi};
  if (r > outer + tolerance || r < inner - tolerance) {
    result.classification = TwoLinkClass::kUnreachable;
    set_closest(r > outer ? stretched : folded);
    return result;
  }
  if (r >= outer - tolerance || r <= inner + tolerance) {
    result.classification = TwoLinkClass::kBoundary;
    result.solutions[0] = r >= outer - tolerance ? stretched : folded;
    result.count = 1;
    set_closest(result.solutions[0]);
    return result;
  }
  // Law of cosines on the triangle (origin, elbow, target).
  const double c2 = std::clamp((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2), -1.0, 1.0);
  const double s2 = std::sqrt((1.0 - c2) * (1.0 + c2));
  const double theta2 = std::atan2(s2, c2);
  const double beta = std::atan2(l2 * s2, l1 + l2 * c2);
  result.classification = TwoLinkClass::kReachable;
  result.solutions[0] = {wrap(theta_t - beta), theta2};
  result.solutions[1] = {wrap(theta_t + beta), -theta2};
  result.count = 2;
  set_closest(result.solutions[0]);
  return result;
}

}  // namespace kinema::ik
