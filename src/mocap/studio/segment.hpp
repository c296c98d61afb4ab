#pragma once
// Body capsules (limbs and trunk for occlusion) and the segment distances they need.
#include <algorithm>
#include <span>
#include <string_view>
#include <vector>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/studio/marker_set.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::mocap::detail {

// Radius of the body part a bone belongs to, from its joint's name (the joint whose frame the bone
// moves with): adult proportions, metres. Checked most specific first ("ForeArm" before "Arm").
inline double segment_radius(std::string_view name) {
  const auto has = [&](std::string_view part) { return name.find(part) != std::string_view::npos; };
  if (has("UpLeg") || has("Thigh") || has("thigh") || has("UpperLeg")) return 0.065;
  if (has("Toe") || has("toe")) return 0.025;
  if (has("Foot") || has("Ankle") || has("foot")) return 0.035;
  if (has("Leg") || has("Shin") || has("Knee") || has("shin")) return 0.045;
  if (has("Hand") || has("Wrist") || has("Finger") || has("Thumb") || has("Index") || has("hand"))
    return 0.025;
  if (has("ForeArm") || has("Elbow") || has("LowerArm") || has("forearm")) return 0.032;
  if (has("Arm") || has("Shldr") || has("arm")) return 0.04;
  if (has("Head") || has("head")) return 0.09;
  if (has("Neck") || has("neck")) return 0.045;
  if (has("Shoulder") || has("Collar") || has("Clavicle")) return 0.045;
  if (has("Spine") || has("Back") || has("Chest") || has("Hips") || has("Hip") || has("Pelvis") ||
      has("pelvis") || has("abdomen") || has("root"))
    return 0.1;
  return 0.04;
}

// One capsule per bone longer than 2 cm, radius by segment_radius of the bone's parent joint.
inline std::vector<BodyCapsule> body_capsules(const skeleton::Skeleton& skeleton,
                                              std::span<const math::RigidTransform> rest) {
  std::vector<BodyCapsule> capsules;
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const skeleton::JointId child(static_cast<skeleton::JointId::rep_type>(i));
    const skeleton::JointId parent = skeleton.parent(child);
    if (!parent.valid()) continue;
    if ((rest[i].translation - rest[parent.index()].translation).norm() < 0.02) continue;
    capsules.push_back(
        {.joint = parent, .child = child, .radius_m = segment_radius(skeleton.name(parent))});
  }
  return capsules;
}

// Smallest distance between the segments p0–p1 and q0–q1 (Ericson, Real-Time Collision
// Detection, 5.1.9), robust to degenerate segments.
inline double segment_distance(const math::Vec3& p0, const math::Vec3& p1, const math::Vec3& q0,
                               const math::Vec3& q1) {
  const math::Vec3 d1 = p1 - p0;
  const math::Vec3 d2 = q1 - q0;
  const math::Vec3 r = p0 - q0;
  const double a = d1.squaredNorm();
  const double e = d2.squaredNorm();
  const double f = d2.dot(r);
  double s = 0.0;
  double t = 0.0;
  if (a <= 1e-18 && e <= 1e-18) return r.norm();
  if (a <= 1e-18) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= 1e-18) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > 1e-18 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

}  // namespace kinema::mocap::detail
