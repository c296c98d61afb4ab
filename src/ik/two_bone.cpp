#include "kinema/ik/two_bone.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "pose_edit.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/math/axis_angle.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/swing_twist.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::ik {
namespace {

using math::Quat;
using math::Vec3;

// Any unit vector perpendicular to unit v.
Vec3 perpendicular(const Vec3& v) noexcept {
  const Vec3 other = std::abs(v.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return v.cross(other).normalized();
}

// Normalisation by one reciprocal square root and multiplications (Eigen's normalized() divides
// each component).
[[gnu::always_inline]] inline Quat unit(const Quat& q) noexcept {
  const double n2 = q.coeffs().squaredNorm();
  return n2 > 0.0 ? Quat(q.coeffs() * (1.0 / std::sqrt(n2))) : Quat::Identity();
}

[[gnu::always_inline]] inline Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {a.y() * b.z() - a.z() * b.y(), a.z() * b.x() - a.x() * b.z(),
          a.x() * b.y() - a.y() * b.x()};
}

// The quaternion of the rotation F_new F_oldᵀ of two orthonormal frames given by their first two
// axes (the third is their cross product), without forming the matrix: Shepperd's method on
// m_ij = Σ_k new_k[i] old_k[j].
[[gnu::always_inline]] inline Quat frame_rotation(const Vec3& new_x, const Vec3& new_y,
                                                  const Vec3& old_x, const Vec3& old_y) noexcept {
  const Vec3 new_z = cross(new_x, new_y);
  const Vec3 old_z = cross(old_x, old_y);
  double m[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      m[i][j] = new_x[i] * old_x[j] + new_y[i] * old_y[j] + new_z[i] * old_z[j];
  }
  // Shepperd: divide by the largest of 4w², 4x², 4y², 4z² for accuracy.
  const double trace = m[0][0] + m[1][1] + m[2][2];
  if (trace >= m[0][0] && trace >= m[1][1] && trace >= m[2][2]) {
    const double t = std::sqrt(1.0 + trace);
    const double k = 0.5 / t;
    return Quat(0.5 * t, (m[2][1] - m[1][2]) * k, (m[0][2] - m[2][0]) * k, (m[1][0] - m[0][1]) * k);
  }
  if (m[0][0] >= m[1][1] && m[0][0] >= m[2][2]) {
    const double t = std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    const double k = 0.5 / t;
    return Quat((m[2][1] - m[1][2]) * k, 0.5 * t, (m[0][1] + m[1][0]) * k, (m[0][2] + m[2][0]) * k);
  }
  if (m[1][1] >= m[2][2]) {
    const double t = std::sqrt(1.0 - m[0][0] + m[1][1] - m[2][2]);
    const double k = 0.5 / t;
    return Quat((m[0][2] - m[2][0]) * k, (m[0][1] + m[1][0]) * k, 0.5 * t, (m[1][2] + m[2][1]) * k);
  }
  const double t = std::sqrt(1.0 - m[0][0] - m[1][1] + m[2][2]);
  const double k = 0.5 / t;
  return Quat((m[1][0] - m[0][1]) * k, (m[0][2] + m[2][0]) * k, (m[1][2] + m[2][1]) * k, 0.5 * t);
}

// q v q* for unit q, inline (Eigen's out-of-line _transformVector dominated the profile):
// v + 2w (u × v) + 2 u × (u × v) with u the vector part.
[[gnu::always_inline]] inline Vec3 rotate(const Quat& q, const Vec3& v) noexcept {
  const Vec3 u = q.vec();
  const Vec3 t = 2.0 * cross(u, v);
  return v + q.w() * t + cross(u, t);
}

// The smallest rotation taking unit a to unit b (math::rotation_between without its
// normalisations).
[[gnu::always_inline]] inline Quat unit_rotation_between(const Vec3& a, const Vec3& b) noexcept {
  const double d = a.dot(b);
  if (d < -1.0 + 1e-12) {
    const Vec3 axis = perpendicular(a);
    return {0.0, axis.x(), axis.y(), axis.z()};
  }
  const Vec3 c = a.cross(b);
  return unit(Quat(1.0 + d, c.x(), c.y(), c.z()));
}

[[gnu::always_inline]] inline Quat weighted(const Quat& correction, double weight) noexcept {
  if (weight >= 1.0) return correction;
  if (weight <= 0.0) return Quat::Identity();
  return math::slerp(Quat::Identity(), correction, weight);
}

bool finite(const Vec3& v) noexcept { return v.allFinite(); }

}  // namespace

TwoBoneResult solve_two_bone(const Vec3& start, const Vec3& mid, const Vec3& end,
                             const Vec3& target, const TwoBoneOptions& options) noexcept {
  TwoBoneResult result;
  for (auto& s : result.solutions) {
    s.mid_position = mid;
    s.end_position = end;
  }
  const Vec3 bone1 = mid - start;
  const Vec3 bone2 = end - mid;
  const double l1 = bone1.norm();
  const double l2 = bone2.norm();
  const double reach = l1 + l2;
  const Vec3 to_target = target - start;
  const double raw = to_target.norm();
  if (!finite(start) || !finite(mid) || !finite(end) || !finite(target) || !finite(options.pole) ||
      !std::isfinite(options.twist) || !std::isfinite(options.soften) ||
      !std::isfinite(options.weight) || l1 <= 1e-12 * (1.0 + reach) ||
      l2 <= 1e-12 * (1.0 + reach) || raw <= 1e-12 * reach) {
    result.distance = (end - target).norm();
    return result;
  }
  const Vec3 u = to_target * (1.0 / raw);
  double d = raw;
  const double soften = std::clamp(options.soften, 1e-6, 1.0);
  const double soft_start = soften * reach;
  if (soften < 1.0 && d > soft_start) {
    // Soft IK: the remaining extension is approached exponentially, so the knee does not snap.
    const double span = reach - soft_start;
    d = soft_start + span * (1.0 - std::exp(-(d - soft_start) / span));
  }
  d = std::clamp(d, std::abs(l1 - l2), reach);

  // The bend plane: spanned by u and the pole's part perpendicular to u.
  Vec3 side = options.pole - options.pole.dot(u) * u;
  if (side.squaredNorm() <= 1e-18 * (1.0 + options.pole.squaredNorm()))
    side = bone1 - bone1.dot(u) * u;
  const double side_norm2 = side.squaredNorm();
  side =
      side_norm2 <= 1e-24 * l1 * l1 ? perpendicular(u) : Vec3(side * (1.0 / std::sqrt(side_norm2)));
  if (options.twist != 0.0) side = Quat(Eigen::AngleAxisd(options.twist, u)) * side;
  const Vec3 normal_target =
      -u.cross(side);  // the plane normal bone1 × (end − start) has for solution 0

  const double cos_alpha = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0);
  const double sin_alpha = std::sqrt((1.0 - cos_alpha) * (1.0 + cos_alpha));
  const Vec3 old_x = bone1 * (1.0 / l1);
  const Vec3 old_normal_raw = old_x.cross(end - start);
  const double old_normal_norm = old_normal_raw.norm();
  const bool old_straight = old_normal_norm <= 1e-12 * l1 * reach;
  const Vec3 old_normal =
      old_straight ? Vec3::Zero() : Vec3(old_normal_raw * (1.0 / old_normal_norm));
  const Vec3 wanted_end = start + d * u;

  // Few square roots on purpose (this runs per limb per frame): unit vectors stay unit by
  // construction. The upper bone's corrections, unweighted. Solution 1's frame is solution 0's
  // turned about the plane normal by 2α (bone 1 from +α to −α about the target line): the
  // half-angle quaternion (cos α, sin α n) needs no square root.
  std::array<Quat, 2> upper;
  for (int s = 0; s < 2; ++s) {
    const double sign = s == 0 ? 1.0 : -1.0;
    const Vec3 new_x = cos_alpha * u + sign * sin_alpha * side;  // unit: u ⟂ side, both unit
    if (old_straight) {
      upper[static_cast<std::size_t>(s)] = unit_rotation_between(old_x, new_x);
    } else if (s == 0) {
      // Keep the chain's roll: the old frame (bone 1, old plane normal) onto the new one (bone 1,
      // target plane normal — the same for both solutions, so solution 1 bends the mid joint the
      // other way). Both frames are orthonormal, so the quaternion of F_new F_oldᵀ is unit.
      upper[0] = frame_rotation(new_x, normal_target, old_x, old_normal);
    } else {
      const Vec3 half = sin_alpha * normal_target;
      upper[1] = Quat(cos_alpha, half.x(), half.y(), half.z()) * upper[0];
    }
  }
  // The mid joint turns about the plane normal n (r1 carries the old normal onto it) from the
  // bone-2 angle θ_old (relative to bone 1, about n) to θ_new: cos θ_new = (d cos α − L1) / L2,
  // sin θ_new = ±d sin α / L2 (+ for solution 0); cos θ_old and sin θ_old ≥ 0 from the old chain.
  // Half angles by one square root and one division each, all independent of r1.
  const bool analytic_mid = !old_straight && options.weight >= 1.0;
  std::array<Quat, 2> lower{Quat::Identity(), Quat::Identity()};
  if (analytic_mid) {
    const double inv_l2 = 1.0 / l2;
    auto half = [](double c, double s, double& hc, double& hs) {
      c = std::clamp(c, -1.0, 1.0);
      if (c >= 0.0) {
        hc = std::sqrt(0.5 * (1.0 + c));
        hs = s / (2.0 * hc);
      } else {
        hs = std::copysign(std::sqrt(0.5 * (1.0 - c)), s);
        hc = std::abs(s) / (2.0 * std::abs(hs));
      }
    };
    double old_hc = 1.0, old_hs = 0.0, new_hc = 1.0, new_hs = 0.0;
    half(old_x.dot(bone2) * inv_l2, old_normal_norm * inv_l2, old_hc, old_hs);
    half((d * cos_alpha - l1) * inv_l2, d * sin_alpha * inv_l2, new_hc, new_hs);
    for (int s = 0; s < 2; ++s) {
      const double sign = s == 0 ? 1.0 : -1.0;  // solution 1: θ_new → −θ_new
      const double c = new_hc * old_hc + sign * new_hs * old_hs;
      const double h = sign * new_hs * old_hc - new_hc * old_hs;
      const Vec3 axis = h * normal_target;
      lower[static_cast<std::size_t>(s)] = Quat(c, axis.x(), axis.y(), axis.z());
    }
  }
  for (int s = 0; s < 2; ++s) {
    const Quat r1 = weighted(upper[static_cast<std::size_t>(s)], options.weight);
    const Vec3 new_mid = start + rotate(r1, bone1);
    const Vec3 turned_bone2 = rotate(r1, bone2);
    if (analytic_mid) {
      TwoBoneSolution& out = result.solutions[static_cast<std::size_t>(s)];
      out.start_correction = r1;
      out.mid_correction = lower[static_cast<std::size_t>(s)];
      out.mid_position = new_mid;
      out.end_position = new_mid + rotate(out.mid_correction, turned_bone2);
      continue;
    }
    const Vec3 wanted_bone2 = wanted_end - new_mid;
    // |turned| = L2 and, at full weight, |wanted| = L2 by the law of cosines: no square root.
    const double lengths = options.weight >= 1.0
                               ? l2 * l2
                               : std::sqrt(turned_bone2.squaredNorm() * wanted_bone2.squaredNorm());
    const double dot = turned_bone2.dot(wanted_bone2);
    Quat r2 = Quat::Identity();
    if (dot < (-1.0 + 1e-12) * lengths) {
      // Half-turn: about the plane normal, not an arbitrary axis.
      const Vec3 n2 = normal_target.normalized();
      r2 = Quat(0.0, n2.x(), n2.y(), n2.z());
    } else if (lengths > 0.0) {
      const Vec3 c = turned_bone2.cross(wanted_bone2);
      r2 = unit(Quat(lengths + dot, c.x(), c.y(), c.z()));
    }
    r2 = weighted(r2, options.weight);
    TwoBoneSolution& out = result.solutions[static_cast<std::size_t>(s)];
    out.start_correction = r1;
    out.mid_correction = r2;
    out.mid_position = new_mid;
    out.end_position = new_mid + rotate(r2, turned_bone2);
  }
  result.distance = (result.solutions[0].end_position - target).norm();
  result.reached = result.distance <= 1e-9 * (1.0 + reach);
  return result;
}

core::Result<TwoBoneResult> solve_two_bone(const skeleton::Skeleton& skeleton, std::span<double> q,
                                           skeleton::JointId start, skeleton::JointId mid,
                                           skeleton::JointId end, const Vec3& target,
                                           const TwoBoneOptions& options, int bend) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "solve_two_bone: q has the wrong size");
  for (const auto j : {start, mid, end}) {
    if (!j.valid() || j.index() >= skeleton.joint_count()) {
      return core::invalid_argument("solve_two_bone: a joint id is out of range");
    }
  }
  if (start == mid || mid == end || !skeleton.is_ancestor(start, mid) ||
      !skeleton.is_ancestor(mid, end)) {
    return core::invalid_argument(
        fmt::format("solve_two_bone: '{}', '{}', '{}' are not a chain (each joint an ancestor "
                    "of the next)",
                    skeleton.name(start), skeleton.name(mid), skeleton.name(end)));
  }
  if (bend != 0 && bend != 1) {
    return core::invalid_argument("solve_two_bone: bend must be 0 or 1");
  }
  std::vector<math::RigidTransform> world(skeleton.joint_count());
  skeleton::forward_kinematics(skeleton, q, world);
  const auto at = [&](skeleton::JointId j) {
    return world[static_cast<std::size_t>(j.index())].translation;
  };
  const TwoBoneResult result = solve_two_bone(at(start), at(mid), at(end), target, options);
  const TwoBoneSolution& chosen = result.solutions[static_cast<std::size_t>(bend)];
  if (auto done = detail::rotate_joint_in_world(skeleton, q, world, start, chosen.start_correction);
      !done) {
    return done.error();
  }
  skeleton::forward_kinematics(skeleton, q, world);
  if (auto done = detail::rotate_joint_in_world(skeleton, q, world, mid, chosen.mid_correction);
      !done) {
    return done.error();
  }
  return result;
}

Quat aim_correction(const math::RigidTransform& world_from_joint, const Vec3& target,
                    const AimOptions& options) noexcept {
  const Vec3 origin = world_from_joint.translation;
  if (!finite(target) || !finite(options.forward_in_joint) || !finite(options.up_in_joint) ||
      !finite(options.up) || !finite(options.offset_in_joint) ||
      options.forward_in_joint.norm() < 1e-12) {
    return Quat::Identity();
  }
  const Vec3 forward_j = options.forward_in_joint.normalized();
  Vec3 up_j = options.up_in_joint - options.up_in_joint.dot(forward_j) * forward_j;
  up_j = up_j.norm() < 1e-9 ? perpendicular(forward_j) : up_j.normalized();
  math::Mat3 joint_basis;
  joint_basis << forward_j, up_j, forward_j.cross(up_j);
  Quat rotation = world_from_joint.rotation;
  // Rotating about the joint origin moves an offset aim origin; a few fixed-point steps converge
  // (the offset is small against the target distance), and one step is exact without offset.
  const int steps = options.offset_in_joint.squaredNorm() > 0.0 ? 64 : 1;
  for (int step = 0; step < steps; ++step) {
    const Quat before = rotation;
    const Vec3 aim_from = origin + rotation * options.offset_in_joint;
    const Vec3 to_target = target - aim_from;
    if (to_target.norm() < 1e-12 * (1.0 + target.norm())) break;
    const Vec3 forward_w = to_target.normalized();
    Vec3 up_w = options.up - options.up.dot(forward_w) * forward_w;
    if (up_w.norm() < 1e-9 * (1.0 + options.up.norm())) {
      const Vec3 current_up = rotation * up_j;
      up_w = current_up - current_up.dot(forward_w) * forward_w;
      if (up_w.norm() < 1e-9) up_w = perpendicular(forward_w);
    }
    up_w.normalize();
    math::Mat3 world_basis;
    world_basis << forward_w, up_w, forward_w.cross(up_w);
    rotation = Quat(math::Mat3(world_basis * joint_basis.transpose())).normalized();
    if (step > 0 && rotation.angularDistance(before) < 1e-15) break;
  }
  return weighted((rotation * world_from_joint.rotation.conjugate()).normalized(), options.weight);
}

core::Result<void> solve_aim(const skeleton::Skeleton& skeleton, std::span<double> q,
                             skeleton::JointId j, const Vec3& target, const AimOptions& options) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "solve_aim: q has the wrong size");
  if (!j.valid() || j.index() >= skeleton.joint_count()) {
    return core::invalid_argument("solve_aim: the joint id is out of range");
  }
  std::vector<math::RigidTransform> world(skeleton.joint_count());
  skeleton::forward_kinematics(skeleton, q, world);
  const Quat correction =
      aim_correction(world[static_cast<std::size_t>(j.index())], target, options);
  return detail::rotate_joint_in_world(skeleton, q, world, j, correction);
}

}  // namespace kinema::ik
