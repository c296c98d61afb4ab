#include "kinema/skeleton/generic_humanoid.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

namespace kinema::skeleton {
namespace {

using math::Vec3;

// Joint centres of the T-pose, fractions of the height (docs in the header: Winter 2009, Fig. 4.1).
constexpr double kHip = 0.530;
constexpr double kKnee = 0.285;
constexpr double kAnkle = 0.039;
constexpr double kHipHalfWidth = 0.051;
constexpr double kShoulderHeight = 0.818 - 0.018;
constexpr double kShoulderHalfWidth = 0.1;
constexpr double kUpperArm = 0.186;
constexpr double kForearm = 0.146;
constexpr double kHandToKnuckles = 0.075;  // the hand's 0.108 H to the middle finger's base

}  // namespace

core::Result<GenericHumanoid> generic_humanoid(double height_m) {
  if (!std::isfinite(height_m) || height_m < 0.3 || height_m > 3.0)
    return core::invalid_argument(
        fmt::format("the generic humanoid's height must be 0.3 … 3 m, not {} m", height_m));
  struct Joint {
    std::string name;
    std::string parent;
    Vec3 at;  // fractions of the height
    bool site;
  };
  std::vector<Joint> joints = {
      {"pelvis", "", Vec3(0.0, 0.0, kHip), false},
      // The trunk joints have no landmark in Winter's table: placed so that the sets' T10 and
      // sternum markers sit where real captures have them.
      {"spine", "pelvis", Vec3(0.0, 0.0, 0.630), false},
      {"chest", "spine", Vec3(0.0, 0.0, 0.760), false},
      {"neck", "chest", Vec3(0.0, 0.0, 0.818), false},
      {"head", "neck", Vec3(0.0, 0.0, 0.870), false},
      {"head_top", "head", Vec3(0.0, 0.0, 1.0), true},
  };
  for (const double s : {-1.0, 1.0}) {
    const std::string side = s < 0.0 ? "left_" : "right_";
    const double arm_z = kShoulderHeight;
    joints.push_back({side + "clavicle", "chest", Vec3(s * 0.015, 0.0, arm_z), false});
    joints.push_back(
        {side + "shoulder", side + "clavicle", Vec3(s * kShoulderHalfWidth, 0.0, arm_z), false});
    joints.push_back({side + "elbow", side + "shoulder",
                      Vec3(s * (kShoulderHalfWidth + kUpperArm), 0.0, arm_z), false});
    joints.push_back({side + "wrist", side + "elbow",
                      Vec3(s * (kShoulderHalfWidth + kUpperArm + kForearm), 0.0, arm_z), false});
    joints.push_back(
        {side + "finger", side + "wrist",
         Vec3(s * (kShoulderHalfWidth + kUpperArm + kForearm + kHandToKnuckles), 0.0, arm_z),
         true});
    joints.push_back({side + "hip", "pelvis", Vec3(s * kHipHalfWidth, 0.0, kHip), false});
    joints.push_back({side + "knee", side + "hip", Vec3(s * kHipHalfWidth, 0.0, kKnee), false});
    joints.push_back({side + "ankle", side + "knee", Vec3(s * kHipHalfWidth, 0.0, kAnkle), false});
    // The toe role sits at the metatarsal heads, about half the foot's length (0.152 H) in
    // front of the ankle's vertical.
    joints.push_back({side + "toe", side + "ankle", Vec3(s * kHipHalfWidth, 0.08, 0.012), true});
  }
  SkeletonDesc desc;
  for (const Joint& j : joints) {
    JointDesc d;
    d.name = j.name;
    d.parent = j.parent;
    Vec3 parent_at = Vec3::Zero();
    for (const Joint& p : joints)
      if (p.name == j.parent) parent_at = p.at;
    d.offset.translation = height_m * (j.at - parent_at);
    if (j.site) {
      d.is_site = true;
      d.articulation = FixedJoint{};
    } else if (j.parent.empty()) {
      d.articulation = FreeJoint{};
    } else {
      d.articulation = BallJoint{};
    }
    desc.joints.push_back(std::move(d));
  }
  auto built = Skeleton::build(desc);
  if (!built) return built.error();
  GenericHumanoid out{.skeleton = std::move(*built), .roles = {}};
  for (const HumanoidRole role : humanoid_roles()) {
    const auto i = static_cast<std::size_t>(role);
    out.roles.joints[i] = out.skeleton.find(to_string(role));
    out.roles.found_by[i] = RoleSource::kName;
  }
  return out;
}

}  // namespace kinema::skeleton
