#pragma once
/// @file
/// Humanoid characterisation: which joint of a skeleton plays which anatomical *role* (pelvis,
/// left_knee, …), whatever the skeleton's naming scheme (CMU, Mixamo, Character Creator, Bandai
/// Namco, SMPL, OpenSim, MotionBuilder, or names that say nothing).
///
/// A role names the joint that rotates the body segment hanging from it: `left_hip` is the joint
/// at the hip centre whose child is at the knee (CMU's LeftUpLeg, not the LHipJoint offset bone
/// above it), `left_knee` the joint at the knee, `left_clavicle` the joint that swings the
/// shoulder girdle. Sites (BVH End Sites) may serve for the terminal roles `head_top`,
/// `*_finger` and `*_toe`.
///
/// Roles are found two ways and the two are combined:
/// - by *structure*, from the tree and one pose's geometry (unit- and orientation-free): the legs
///   and the arms are the two pairs of sibling branches of similar length (legs the pair nearer
///   the root), the pelvis is the legs' parent, the chest the arms' parent; inside a limb the hip
///   and knee (shoulder and elbow) start its two longest consecutive segments; zero-length bones
///   (a joint at its parent's place) are passed over; left and right come from the figure's facing
///   direction (toes forward, pelvis → chest up, right = forward × up);
/// - by *name*: names normalised (case, separators, namespaces such as `mixamorig:`, prefixes
///   such as `CC_Base_`, side tokens Left/L/_l/.L/l-prefix) and matched against synonyms
///   (thigh/upleg/upperleg/femur, calf/shin/leg/lowerleg/tibia, forearm/lowerarm/elbow/ulna, …).
/// A name decides where it names the role unambiguously inside the limb structure found; where
/// several joints are named alike (CMU's LHipJoint and LeftUpLeg both say "left hip"), structure
/// picks among them; where no name says the role, structure alone decides. Names decide the
/// sides where they give them. Overrides (role → joint name) come last.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// The joint roles of a humanoid, in a fixed order (the order `kinema bvh roles` prints).
enum class HumanoidRole : std::uint8_t {
  kPelvis,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kHeadTop,
  kLeftClavicle,
  kLeftShoulder,
  kLeftElbow,
  kLeftWrist,
  kLeftFinger,
  kLeftHip,
  kLeftKnee,
  kLeftAnkle,
  kLeftToe,
  kRightClavicle,
  kRightShoulder,
  kRightElbow,
  kRightWrist,
  kRightFinger,
  kRightHip,
  kRightKnee,
  kRightAnkle,
  kRightToe,
};

/// Number of roles.
inline constexpr std::size_t kHumanoidRoleCount = 24;

/// Every role, in enum order.
[[nodiscard]] std::span<const HumanoidRole> humanoid_roles() noexcept;
/// "pelvis", "spine", …, "left_clavicle", …, "right_toe".
[[nodiscard]] std::string_view to_string(HumanoidRole role) noexcept;
/// The inverse of to_string(HumanoidRole); fails with kParse listing the names.
[[nodiscard]] core::Result<HumanoidRole> parse_humanoid_role(std::string_view name);
/// True for the roles every humanoid must have: pelvis, head, and per side hip, knee, ankle,
/// shoulder, elbow, wrist.
[[nodiscard]] bool is_required(HumanoidRole role) noexcept;

/// How a role's joint was found.
enum class RoleSource : std::uint8_t {
  kName,       ///< The joint's normalised name says the role.
  kStructure,  ///< No name decided; the tree and the pose's geometry did.
  kOverride,   ///< Given by the caller (an override file).
  kAbsent,     ///< No joint: an optional role the skeleton lacks (or an override said none).
};

/// "name", "structure", "override", "absent".
[[nodiscard]] std::string_view to_string(RoleSource source) noexcept;
/// The inverse of to_string(RoleSource); fails with kParse listing the names.
[[nodiscard]] core::Result<RoleSource> parse_role_source(std::string_view name);

/// The role → joint map of one skeleton.
struct HumanoidMap {
  std::array<JointId, kHumanoidRoleCount> joints{};  ///< Invalid id: absent.
  std::array<RoleSource, kHumanoidRoleCount> found_by{};

  /// The role's joint, or an invalid id when absent.
  [[nodiscard]] JointId operator[](HumanoidRole role) const {
    return joints[static_cast<std::size_t>(role)];
  }
  [[nodiscard]] RoleSource source(HumanoidRole role) const {
    return found_by[static_cast<std::size_t>(role)];
  }
  /// The role that `joint` plays, if any (the first in enum order).
  [[nodiscard]] std::optional<HumanoidRole> role_of(JointId joint) const;
};

/// Roles given by hand: role → joint name (std::nullopt: the role is absent). Later entries for
/// the same role win.
struct RoleOverrides {
  std::vector<std::pair<HumanoidRole, std::optional<std::string>>> roles{};
};

/// Maps `skeleton`'s joints to roles. `joint_positions` (one per joint, any unit and orientation;
/// e.g. the translations of forward_kinematics at a pose where the figure stands or walks) give
/// the geometry. Fails with kInvalidArgument when the positions do not match the skeleton or all
/// coincide, when an override names an unknown joint or makes a required role absent, and when a
/// required role is found neither by name nor by structure (the message names the roles missing
/// and why). Cost: about the joint count times the tree depth (microseconds for 100 joints).
[[nodiscard]] core::Result<HumanoidMap> map_humanoid(const Skeleton& skeleton,
                                                     std::span<const math::Vec3> joint_positions,
                                                     const RoleOverrides& overrides = {});

/// map_humanoid at the motion's first frame (the rest pose when it has no frames): a first frame
/// carries the geometry even where the rest pose does not (files whose position channels replace
/// the offsets, rigs whose rest pose is not a standing figure).
[[nodiscard]] core::Result<HumanoidMap> map_humanoid(const Motion& motion,
                                                     const RoleOverrides& overrides = {});

/// True when, at `joint_positions`, the figure stands: the head is above the pelvis and both
/// ankles below their hips along the pelvis → head direction (each leg within ~45° of it), with a
/// pelvis → head distance of at least a tenth of the figure's size.
[[nodiscard]] bool is_standing(const HumanoidMap& map, std::span<const math::Vec3> joint_positions);

/// The pose to place things on the figure at (markers, capsules): the rest pose when the figure
/// stands in it, else the first frame (where most files start standing or walking). The rest
/// pose for a motion without frames.
[[nodiscard]] std::vector<double> standing_pose(const Motion& motion, const HumanoidMap& map);

/// World positions of every joint at pose q (forward_kinematics' translations).
[[nodiscard]] std::vector<math::Vec3> joint_positions(const Skeleton& skeleton,
                                                      std::span<const double> q);

}  // namespace kinema::skeleton
