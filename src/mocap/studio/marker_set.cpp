#include "kinema/mocap/studio/marker_set.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "segment.hpp"

#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::mocap {
namespace {

using core::ErrorCode;
using core::make_error;
using math::Vec3;
using skeleton::JointId;

struct RoleAliases {
  std::string_view role;
  std::vector<std::string_view> names;
};

// Joint names per role, most specific first. CMU/cgspeed names lead (the bundled motions).
const std::vector<RoleAliases>& roles() {
  static const std::vector<RoleAliases> table = {
      {"pelvis", {"Hips", "hip", "Hip", "pelvis", "Pelvis", "root", "Root"}},
      {"spine", {"Spine", "LowerBack", "abdomen", "Abdomen", "spine", "Spine0"}},
      {"chest", {"Spine1", "Spine2", "Chest", "chest", "thorax", "Thorax", "UpperBack"}},
      {"neck", {"Neck", "neck", "Neck1"}},
      {"head", {"Head", "head"}},
      {"head_top", {"Head_End", "head_End", "HeadTop_End", "Head_end", "HeadEnd"}},
      {"left_clavicle", {"LeftShoulder", "LeftCollar", "lCollar", "LeftClavicle", "l_clavicle"}},
      {"left_shoulder", {"LeftArm", "LeftUpperArm", "lShldr", "l_shoulder", "LeftUpArm"}},
      {"left_elbow", {"LeftForeArm", "LeftElbow", "lForeArm", "l_elbow", "LeftLowerArm"}},
      {"left_wrist", {"LeftHand", "LeftWrist", "lHand", "l_wrist"}},
      {"left_finger",
       {"LeftHandIndex1", "LeftFingerBase", "LeftHand_End", "lHand_End", "LeftHandMiddle1"}},
      {"left_hip", {"LeftUpLeg", "LeftHip", "lThigh", "LeftThigh", "l_hip", "LeftUpperLeg"}},
      {"left_knee", {"LeftLeg", "LeftKnee", "lShin", "LeftShin", "l_knee", "LeftLowerLeg"}},
      {"left_ankle", {"LeftFoot", "LeftAnkle", "lFoot", "l_ankle"}},
      {"left_toe", {"LeftToeBase", "LeftToe", "lToe", "LeftFoot_End", "l_toe"}},
      {"right_clavicle",
       {"RightShoulder", "RightCollar", "rCollar", "RightClavicle", "r_clavicle"}},
      {"right_shoulder", {"RightArm", "RightUpperArm", "rShldr", "r_shoulder", "RightUpArm"}},
      {"right_elbow", {"RightForeArm", "RightElbow", "rForeArm", "r_elbow", "RightLowerArm"}},
      {"right_wrist", {"RightHand", "RightWrist", "rHand", "r_wrist"}},
      {"right_finger",
       {"RightHandIndex1", "RightFingerBase", "RightHand_End", "rHand_End", "RightHandMiddle1"}},
      {"right_hip", {"RightUpLeg", "RightHip", "rThigh", "RightThigh", "r_hip", "RightUpperLeg"}},
      {"right_knee", {"RightLeg", "RightKnee", "rShin", "RightShin", "r_knee", "RightLowerLeg"}},
      {"right_ankle", {"RightFoot", "RightAnkle", "rFoot", "r_ankle"}},
      {"right_toe", {"RightToeBase", "RightToe", "rToe", "RightFoot_End", "r_toe"}},
  };
  return table;
}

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

// A role through its aliases; a word that is no role is taken as a joint name (user sets).
JointId resolve(const skeleton::Skeleton& skeleton, std::string_view role) {
  for (std::string_view name : role_aliases(role)) {
    const JointId j = skeleton.find(name);
    if (j.valid()) return j;
  }
  return skeleton.find(role);
}

// Distance from point p to the segment a–b.
double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

std::vector<std::string_view> role_aliases(std::string_view role) {
  for (const auto& r : roles())
    if (r.role == role) return r.names;
  return {};
}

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

core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set,
                                            const skeleton::Skeleton& skeleton) {
  const std::size_t n = skeleton.joint_count();
  std::vector<math::RigidTransform> rest(n);
  const std::vector<double> q = skeleton::rest_pose(skeleton);
  skeleton::forward_kinematics(skeleton, q, rest);
  const auto position = [&](JointId j) { return rest[j.index()].translation; };

  const JointId pelvis = resolve(skeleton, "pelvis");
  const JointId left_hip = resolve(skeleton, "left_hip");
  const JointId right_hip = resolve(skeleton, "right_hip");
  const JointId head = resolve(skeleton, "head");
  if (!pelvis.valid() || !left_hip.valid() || !right_hip.valid() || !head.valid())
    return make_error(
        ErrorCode::kInvalidArgument,
        "the skeleton has no pelvis, hips or head under a known name (e.g. Hips, LeftUpLeg, "
        "RightUpLeg, Head): the body frame of the marker set cannot be found");
  Vec3 right = position(right_hip) - position(left_hip);
  Vec3 up = position(head) - position(pelvis);
  if (right.norm() < 1e-3 || up.norm() < 1e-3)
    return make_error(ErrorCode::kInvalidArgument,
                      "the rest pose's hips or head coincide: no body frame");
  up.normalize();
  right = (right - right.dot(up) * up).normalized();
  const Vec3 forward = up.cross(right);
  math::Mat3 world_from_body;
  world_from_body.col(0) = right;
  world_from_body.col(1) = forward;
  world_from_body.col(2) = up;

  PlacedMarkerSet placed;
  placed.diameter_m = set.diameter_m;
  placed.capsules = detail::body_capsules(skeleton, rest);
  const double clearance = 0.5 * set.diameter_m + 0.002;
  for (const MarkerDef& def : set.markers) {
    const auto need = [&](const std::string& role) -> core::Result<JointId> {
      const JointId j = resolve(skeleton, role);
      if (!j.valid())
        return make_error(
            ErrorCode::kInvalidArgument,
            fmt::format("marker {}: the skeleton has no joint for '{}' (looked for {})", def.name,
                        role,
                        role_aliases(role).empty()
                            ? "a joint of that name"
                            : fmt::format("{}", fmt::join(role_aliases(role), ", "))));
      return j;
    };
    auto ride = need(def.ride);
    if (!ride) return ride.error();
    auto anchor = need(def.anchor);
    if (!anchor) return anchor.error();
    Vec3 base = position(*anchor);
    if (!def.toward.empty()) {
      auto toward = need(def.toward);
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

}  // namespace kinema::mocap
