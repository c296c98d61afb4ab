#include "kinema/skeleton/marker_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "kinema/core/assert.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

using core::ErrorCode;
using core::make_error;
using math::Vec3;

// One side's markers; `s` is −1 for the left (toward −right), +1 for the right.
void limb_markers(std::vector<MarkerDef>& out, bool left, bool medial_pairs) {
  const std::string p = left ? "L" : "R";
  const std::string side = left ? "left_" : "right_";
  const double s = left ? -1.0 : 1.0;
  const auto add = [&](const char* name, const char* ride, const char* anchor, const char* toward,
                       double along, Vec3 offset) {
    out.push_back({.name = p + name,
                   .ride = side + ride,
                   .anchor = side + anchor,
                   .toward = toward[0] != '\0' ? side + toward : std::string(),
                   .along = along,
                   .offset_in_body = offset});
  };
  // Arm (rest pose: arms out sideways, palms down).
  add("SHO", "clavicle", "shoulder", "", 0.0, Vec3(0.0, 0.0, 0.05));
  add("UPA", "shoulder", "shoulder", "elbow", 0.5, Vec3(0.0, -0.05, 0.0));
  add("ELB", "elbow", "elbow", "", 0.0, Vec3(0.0, -0.045, 0.0));
  if (medial_pairs) add("ELM", "elbow", "elbow", "", 0.0, Vec3(0.0, 0.045, 0.0));
  add("FRM", "elbow", "elbow", "wrist", 0.5, Vec3(0.0, 0.0, 0.04));
  add("WRA", "elbow", "wrist", "", 0.0, Vec3(0.0, 0.03, 0.0));
  add("WRB", "elbow", "wrist", "", 0.0, Vec3(0.0, -0.03, 0.0));
  add("FIN", "wrist", "wrist", "finger", 0.7, Vec3(0.0, 0.0, 0.02));
  // Leg.
  add("THI", "hip", "hip", "knee", 0.5, Vec3(s * 0.08, 0.0, 0.0));
  add("KNE", "knee", "knee", "", 0.0, Vec3(s * 0.055, 0.0, 0.0));
  if (medial_pairs) add("KNM", "knee", "knee", "", 0.0, Vec3(-s * 0.055, 0.0, 0.0));
  add("TIB", "knee", "knee", "ankle", 0.5, Vec3(s * 0.055, 0.0, 0.0));
  add("ANK", "knee", "ankle", "", 0.0, Vec3(s * 0.045, 0.0, 0.0));
  if (medial_pairs) add("MED", "knee", "ankle", "", 0.0, Vec3(-s * 0.04, 0.0, 0.0));
  add("HEE", "ankle", "ankle", "", 0.0, Vec3(0.0, -0.06, -0.03));
  add("TOE", "ankle", "toe", "", 0.0, Vec3(0.0, 0.01, 0.03));
}

MarkerSet plug_in_gait(bool full) {
  MarkerSet set;
  set.name = full ? "full" : "plug-in-gait";
  auto& m = set.markers;
  const auto add = [&](const char* name, const char* ride, const char* anchor, const char* toward,
                       double along, Vec3 offset) {
    m.push_back({.name = name,
                 .ride = ride,
                 .anchor = anchor,
                 .toward = toward,
                 .along = along,
                 .offset_in_body = offset});
  };
  add("LFHD", "head", "head", "head_top", 0.5, Vec3(-0.06, 0.08, 0.0));
  add("RFHD", "head", "head", "head_top", 0.5, Vec3(0.06, 0.08, 0.0));
  if (!full) {
    add("LBHD", "head", "head", "head_top", 0.5, Vec3(-0.06, -0.09, 0.0));
    add("RBHD", "head", "head", "head_top", 0.5, Vec3(0.06, -0.09, 0.0));
  }
  add("C7", "chest", "neck", "", 0.0, Vec3(0.0, -0.06, 0.0));
  add("T10", "spine", "spine", "chest", 0.5, Vec3(0.0, -0.12, 0.0));
  add("CLAV", "chest", "neck", "", 0.0, Vec3(0.0, 0.07, -0.03));
  add("STRN", "chest", "chest", "neck", 0.3, Vec3(0.0, 0.12, 0.0));
  add("RBAK", "chest", "chest", "neck", 0.5, Vec3(0.08, -0.11, 0.0));
  add("LASI", "pelvis", "pelvis", "", 0.0, Vec3(-0.12, 0.1, 0.06));
  add("RASI", "pelvis", "pelvis", "", 0.0, Vec3(0.12, 0.1, 0.06));
  add("LPSI", "pelvis", "pelvis", "", 0.0, Vec3(-0.05, -0.11, 0.07));
  add("RPSI", "pelvis", "pelvis", "", 0.0, Vec3(0.05, -0.11, 0.07));
  limb_markers(m, true, full);
  limb_markers(m, false, full);
  return set;
}

MarkerSet minimal() {
  MarkerSet set;
  set.name = "minimal";
  const auto add = [&](const char* name, const char* ride, const char* anchor, Vec3 offset) {
    set.markers.push_back({.name = name, .ride = ride, .anchor = anchor, .offset_in_body = offset});
  };
  add("HEAD", "head", "head_top", Vec3(0.0, 0.0, 0.02));
  add("STRN", "chest", "chest", Vec3(0.0, 0.12, 0.0));
  add("LSHO", "left_clavicle", "left_shoulder", Vec3(0.0, 0.0, 0.05));
  add("RSHO", "right_clavicle", "right_shoulder", Vec3(0.0, 0.0, 0.05));
  add("LELB", "left_elbow", "left_elbow", Vec3(0.0, -0.045, 0.0));
  add("RELB", "right_elbow", "right_elbow", Vec3(0.0, -0.045, 0.0));
  add("LWRI", "left_elbow", "left_wrist", Vec3(0.0, 0.0, 0.035));
  add("RWRI", "right_elbow", "right_wrist", Vec3(0.0, 0.0, 0.035));
  add("LASI", "pelvis", "pelvis", Vec3(-0.12, 0.1, 0.06));
  add("RASI", "pelvis", "pelvis", Vec3(0.12, 0.1, 0.06));
  add("LKNE", "left_knee", "left_knee", Vec3(-0.055, 0.0, 0.0));
  add("RKNE", "right_knee", "right_knee", Vec3(0.055, 0.0, 0.0));
  add("LANK", "left_knee", "left_ankle", Vec3(-0.045, 0.0, 0.0));
  add("RANK", "right_knee", "right_ankle", Vec3(0.045, 0.0, 0.0));
  return set;
}

// A role's joint, or the joint of that name (a word that is no role); an error naming the marker
// and what it needs the joint for (`use`: "rides", "is placed from", "is placed toward").
core::Result<JointId> resolve(const Skeleton& skeleton, const HumanoidMap& roles,
                              const std::string& word, const std::string& marker,
                              std::string_view use) {
  if (const auto role = parse_humanoid_role(word)) {
    const JointId j = roles[*role];
    if (!j.valid())
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("marker {} {} the role {}, which this skeleton lacks (no "
                                    "joint found for it; a role file can name one)",
                                    marker, use, word));
    return j;
  }
  const JointId j = skeleton.find(word);
  if (!j.valid())
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("marker {} {} '{}', neither a joint role (pelvis, left_knee, "
                                  "…) nor a joint of the skeleton",
                                  marker, use, word));
  return j;
}

// Radius of the body part a role's segment is (adult proportions, metres).
double role_radius(HumanoidRole role) {
  using R = HumanoidRole;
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
std::vector<BodyCapsule> body_capsules(const Skeleton& skeleton,
                                       std::span<const math::RigidTransform> pose,
                                       const HumanoidMap& roles) {
  const JointId pelvis = roles[HumanoidRole::kPelvis];
  std::vector<BodyCapsule> capsules;
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const JointId child(static_cast<JointId::rep_type>(i));
    const JointId parent = skeleton.parent(child);
    if (!parent.valid()) continue;
    if (pelvis.valid() && skeleton.is_ancestor(child, pelvis)) continue;
    if ((pose[i].translation - pose[parent.index()].translation).norm() < 0.02) continue;
    double radius = 0.04;
    if (pelvis.valid() && skeleton.is_ancestor(parent, pelvis)) radius = 0.1;
    for (JointId j = parent; j.valid(); j = skeleton.parent(j)) {
      if (const auto role = roles.role_of(j)) {
        radius = role_radius(*role);
        break;
      }
    }
    capsules.push_back({.joint = parent, .child = child, .radius_m = radius});
  }
  return capsules;
}

// Distance from point p to the segment a–b.
double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

core::Result<MarkerSet> builtin_marker_set(std::string_view name) {
  if (name == "minimal") return minimal();
  if (name == "full") return plug_in_gait(true);
  if (name == "plug-in-gait" || name == "pig") return plug_in_gait(false);
  return make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("unknown marker set '{}': the built-in sets are minimal (14), full (43), "
                  "plug-in-gait (39)",
                  name));
}

core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set, const Skeleton& skeleton,
                                            const HumanoidMap& roles,
                                            std::span<const double> pose) {
  KINEMA_ASSERT(pose.size() == skeleton.position_count(),
                "place_markers: the pose does not fit the skeleton");
  std::vector<math::RigidTransform> rest(skeleton.joint_count());
  forward_kinematics(skeleton, pose, rest);
  const auto position = [&](JointId j) { return rest[j.index()].translation; };

  const JointId pelvis = roles[HumanoidRole::kPelvis];
  const JointId left_hip = roles[HumanoidRole::kLeftHip];
  const JointId right_hip = roles[HumanoidRole::kRightHip];
  const JointId head = roles[HumanoidRole::kHead];
  if (!pelvis.valid() || !left_hip.valid() || !right_hip.valid() || !head.valid())
    return make_error(ErrorCode::kInvalidArgument,
                      "the role map has no pelvis, hips or head: the body frame of the marker set "
                      "cannot be found");
  Vec3 right = position(right_hip) - position(left_hip);
  Vec3 up = position(head) - position(pelvis);
  if (right.norm() < 1e-3 || up.norm() < 1e-3)
    return make_error(ErrorCode::kInvalidArgument,
                      "the placement pose's hips or head coincide: no body frame");
  up.normalize();
  right = (right - right.dot(up) * up).normalized();
  const Vec3 forward = up.cross(right);
  math::Mat3 world_from_body;
  world_from_body.col(0) = right;
  world_from_body.col(1) = forward;
  world_from_body.col(2) = up;

  PlacedMarkerSet placed;
  placed.diameter_m = set.diameter_m;
  placed.capsules = body_capsules(skeleton, rest, roles);
  const double clearance = 0.5 * set.diameter_m + 0.002;
  for (const MarkerDef& def : set.markers) {
    auto ride = resolve(skeleton, roles, def.ride, def.name, "rides");
    if (!ride) return ride.error();
    auto anchor = resolve(skeleton, roles, def.anchor, def.name, "is placed from");
    if (!anchor) return anchor.error();
    Vec3 base = position(*anchor);
    if (!def.toward.empty()) {
      auto toward = resolve(skeleton, roles, def.toward, def.name, "is placed toward");
      if (!toward) return toward.error();
      base += def.along * (position(*toward) - base);
    }
    const Vec3 offset = world_from_body * def.offset_in_body;
    // Push the marker out along its offset until the ball clears every capsule: on the skin.
    Vec3 p = base + offset;
    const Vec3 direction = offset.norm() > 0.0 ? Vec3(offset.normalized()) : up;
    for (int step = 0; step < 200; ++step) {
      bool inside = false;
      for (const BodyCapsule& c : placed.capsules)
        inside |=
            distance_to_segment(p, position(c.joint), position(c.child)) < c.radius_m + clearance;
      if (!inside) break;
      p += 0.002 * direction;
    }
    placed.markers.push_back({.name = def.name,
                              .ride = *ride,
                              .offset_in_joint = rest[ride->index()].inverse().apply(p)});
  }
  return placed;
}

core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set, const Skeleton& skeleton) {
  const std::vector<double> rest = rest_pose(skeleton);
  auto roles = map_humanoid(skeleton, joint_positions(skeleton, rest));
  if (!roles) return roles.error();
  return place_markers(set, skeleton, *roles, rest);
}

core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set, const Motion& motion,
                                            const RoleOverrides& overrides) {
  auto roles = map_humanoid(motion, overrides);
  if (!roles) return roles.error();
  return place_markers(set, motion.skeleton, *roles, standing_pose(motion, *roles));
}

}  // namespace kinema::skeleton
