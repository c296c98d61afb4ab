#pragma once
// Body capsules (limbs and trunk for occlusion) and the segment distances they need.
#include <algorithm>
#include <span>
#include <vector>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/studio/marker_set.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::mocap::detail {

// Radius of the body part a role's segment is (adult proportions, metres).
inline double role_radius(skeleton::HumanoidRole role) {
  using R = skeleton::HumanoidRole;
  switch (role) {
    case R::kPelvis:
    case R::kSpine:
    case R::kChest:
      return 0.1;
    case R::kNeck:
    case R::kLeftClavicle:
    case R::kRightClavicle:
    case R::kLeftKnee:
    case R::kRightKnee:
      return 0.045;
    case R::kHead:
    case R::kHeadTop:
      return 0.09;
    case R::kLeftShoulder:
    case R::kRightShoulder:
      return 0.04;
    case R::kLeftElbow:
    case R::kRightElbow:
      return 0.032;
    case R::kLeftHip:
    case R::kRightHip:
      return 0.065;
    case R::kLeftAnkle:
    case R::kRightAnkle:
      return 0.035;
    default:
      return 0.025;  // wrists, fingers, toes
  }
}

// One capsule per bone longer than 2 cm, its radius that of the segment its parent joint belongs
// to: the nearest role at or above the joint (CMU's LHipJoint bone is inside the pelvis, a
// finger's knuckle inside the hand). Bones above the pelvis (a ground root) carry none; joints
// outside every role's segment get 4 cm.
inline std::vector<BodyCapsule> body_capsules(const skeleton::Skeleton& skeleton,
                                              std::span<const math::RigidTransform> pose,
                                              const skeleton::HumanoidMap& roles) {
  const skeleton::JointId pelvis = roles[skeleton::HumanoidRole::kPelvis];
  std::vector<BodyCapsule> capsules;
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const skeleton::JointId child(static_cast<skeleton::JointId::rep_type>(i));
    const skeleton::JointId parent = skeleton.parent(child);
    if (!parent.valid()) continue;
    if (pelvis.valid() && skeleton.is_ancestor(child, pelvis)) continue;
    if ((pose[i].translation - pose[parent.index()].translation).norm() < 0.02) continue;
    double radius = 0.04;
    if (pelvis.valid() && skeleton.is_ancestor(parent, pelvis)) radius = 0.1;
    for (skeleton::JointId j = parent; j.valid(); j = skeleton.parent(j)) {
      if (const auto role = roles.role_of(j)) {
        radius = role_radius(*role);
        break;
      }
    }
    capsules.push_back({.joint = parent, .child = child, .radius_m = radius});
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
