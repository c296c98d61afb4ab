#pragma once
/// @file
/// What a joint of a skeleton can do: its articulation (the motion between the parent frame and the
/// joint frame, driven by the joint's values in the pose vector q), its limits, and the id type.
///
/// Frames (docs/conventions.md): every joint has a frame. parent_from_joint = rest offset ·
/// articulation(q) (ArticulationPlacement::kAfterOffset, the usual case: the joint turns about its
/// own origin) or articulation(q) · rest offset (kBeforeOffset: the joint turns about the parent's
/// origin; what re-rooting produces for reversed edges). Angles are radians, lengths metres (or the
/// file's unit where a reader says so).
#include <cstdint>
#include <limits>
#include <optional>
#include <variant>
#include <vector>

#include "kinema/core/strong_id.hpp"
#include "kinema/math/types.hpp"

namespace kinema::skeleton {

/// Index of a joint in a built Skeleton (depth-first order, parent before child).
using JointId = core::StrongId<struct JointTag>;

/// Kind of a 1-DOF channel.
enum class ChannelKind : std::uint8_t {
  kTranslation,  ///< value = metres along the axis, in the articulation frame.
  kRotation,     ///< value = radians about the axis (right-hand rule), through the joint origin.
};

/// One 1-DOF channel of a composite joint (BVH style). `axis` is a unit vector in the articulation
/// frame; BVH's "Zrotation" is {kRotation, +z}. A negative coordinate axis (−y) is allowed: axis
/// conversion and re-rooting produce them, and the BVH writer stores them by negating the values.
struct Channel {
  ChannelKind kind = ChannelKind::kRotation;
  math::Vec3 axis = math::Vec3::UnitZ();

  [[nodiscard]] static Channel rotation(const math::Vec3& axis) {
    return {ChannelKind::kRotation, axis};
  }
  [[nodiscard]] static Channel translation(const math::Vec3& axis) {
    return {ChannelKind::kTranslation, axis};
  }
  friend bool operator==(const Channel&, const Channel&) = default;
};

/// No motion (URDF "fixed", BVH End Sites, markers on a bone). 0 values.
struct FixedJoint {
  friend bool operator==(const FixedJoint&, const FixedJoint&) = default;
};
/// Rotation about a unit axis of the joint frame through its origin. 1 value, radians.
struct RevoluteJoint {
  math::Vec3 axis = math::Vec3::UnitZ();
  friend bool operator==(const RevoluteJoint&, const RevoluteJoint&) = default;
};
/// Translation along a unit axis of the articulation frame. 1 value, metres.
struct PrismaticJoint {
  math::Vec3 axis = math::Vec3::UnitZ();
  friend bool operator==(const PrismaticJoint&, const PrismaticJoint&) = default;
};
/// Any rotation about the joint origin. 4 values in q (unit quaternion w, x, y, z), 3 DOF
/// (angular velocity in the joint frame, the frame after the rotation).
struct BallJoint {
  friend bool operator==(const BallJoint&, const BallJoint&) = default;
};
/// A free rigid motion (a floating root). 7 values in q: translation x, y, z in the articulation
/// frame, then a unit quaternion w, x, y, z; 6 DOF (linear velocity in the articulation frame,
/// angular velocity in the joint frame).
struct FreeJoint {
  friend bool operator==(const FreeJoint&, const FreeJoint&) = default;
};
/// A chain of 1-DOF channels, one value each, radians or metres (BVH's CHANNELS). Translation
/// channels act first, in the articulation frame (as three.js and Blender read BVH, whatever their
/// position in the list); the rotation channels then compose in the order listed:
/// R = R(c1) · R(c2) · … (so "Zrotation Xrotation Yrotation" is R = Rz Rx Ry, intrinsic ZXY).
struct ChannelJoint {
  std::vector<Channel> channels;
  friend bool operator==(const ChannelJoint&, const ChannelJoint&) = default;
};

/// The closed set of articulations.
using Articulation =
    std::variant<FixedJoint, RevoluteJoint, PrismaticJoint, BallJoint, FreeJoint, ChannelJoint>;

/// Where the articulation sits relative to the rest offset (see the file comment).
enum class ArticulationPlacement : std::uint8_t { kAfterOffset, kBeforeOffset };

/// Number of entries the articulation takes in the pose vector q (4 for a ball, 7 for free).
[[nodiscard]] int position_count(const Articulation& articulation) noexcept;
/// Number of degrees of freedom (velocity entries, Jacobian columns): 3 for a ball, 6 for free.
[[nodiscard]] int dof_count(const Articulation& articulation) noexcept;

/// Bounds of one scalar DOF (radians or metres). Infinite bounds mean "unlimited".
struct DofLimit {
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
  friend bool operator==(const DofLimit&, const DofLimit&) = default;
};

/// Swing–twist limit of a ball joint: the rotation q of the joint is split as q = swing · twist
/// about `twist_axis` (joint frame); the swing angle must be ≤ max_swing (a cone of half-angle
/// max_swing round the axis) and the twist angle within [min_twist, max_twist]. Radians.
struct ConeLimit {
  math::Vec3 twist_axis = math::Vec3::UnitY();
  double max_swing = math::kPi;
  double min_twist = -math::kPi;
  double max_twist = math::kPi;
};

}  // namespace kinema::skeleton
