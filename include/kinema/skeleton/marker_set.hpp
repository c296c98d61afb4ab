#pragma once
/// @file
/// Marker sets: where retro-reflective markers sit on a body. Markers are on the skin, at offsets
/// from the joints (not on them: the lecture's point — a marker on the lateral knee moves with the
/// shank and is 5 cm from the joint centre), some in pairs on either side of a joint (medial and
/// lateral knee, ankle, elbow, wrist), so that the joint centre is their midpoint.
///
/// A marker is written against joint *roles* (pelvis, left_knee, …: skeleton/humanoid.hpp), so a
/// set places on any humanoid skeleton whatever its naming scheme (a word that is no role is taken
/// as a joint name), and a body frame taken from the placement pose: right (left hip → right hip),
/// up (pelvis → head), forward = up × right. Offsets are in that frame, metres.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/motion.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::skeleton {

/// One marker of a set, in roles.
struct MarkerDef {
  std::string name{};
  /// Role (or joint name) of the joint whose frame carries the marker (the bone it sits on).
  std::string ride{};
  std::string anchor{};  ///< Role of the joint it is placed from.
  std::string toward{};  ///< Optional role: the marker starts `along` of the way anchor → toward.
  double along = 0.0;
  math::Vec3 offset_in_body = math::Vec3::Zero();  ///< (right, forward, up) at rest, metres.
};

/// A named set of markers and their physical size.
struct MarkerSet {
  std::string name{};
  double diameter_m = 0.014;  ///< Marker ball diameter (14 mm: a common body marker).
  std::vector<MarkerDef> markers{};
};

/// The built-in sets: "minimal" (14 markers: head, sternum, shoulders, elbows, wrists, pelvis,
/// knees, ankles), "full" (43: Plug-in-Gait's body markers without the back of the head plus
/// medial knee, ankle and elbow markers, so that each of those joints has a marker either side)
/// and "plug-in-gait" (39, Vicon's Plug-in-Gait full-body layout and names). kInvalidArgument,
/// listing the names, for any other.
[[nodiscard]] core::Result<MarkerSet> builtin_marker_set(std::string_view name);

/// A marker set placed on a particular skeleton: each marker's riding joint and its fixed position
/// in that joint's frame (metres).
struct PlacedMarker {
  std::string name{};
  JointId ride{};
  math::Vec3 offset_in_joint = math::Vec3::Zero();
};

/// A limb or trunk segment approximated by a capsule for occlusion: the bone from `joint` to
/// `child` (both positions at any pose) and a radius in metres.
struct BodyCapsule {
  JointId joint{};
  JointId child{};
  double radius_m = 0.04;
};

/// Markers and body capsules for a skeleton, ready to animate.
struct PlacedMarkerSet {
  double diameter_m = 0.014;
  std::vector<PlacedMarker> markers{};
  std::vector<BodyCapsule> capsules{};
};

/// Places `set` on `skeleton` (lengths in metres) at pose `pose` (one where the figure stands:
/// standing_pose): resolves each marker's roles through `roles` (a word that is no role
/// is taken as a joint name), builds the body frame from the pose, positions each marker and
/// pushes it out along its offset until its ball clears every body capsule by 2 mm (markers sit on
/// the skin). Capsules are sized by the role of the segment a bone belongs to; bones above the
/// pelvis (a ground root such as Character Creator's RL_BoneRoot) carry none. Fails with
/// kInvalidArgument naming the marker and the role when the role is absent from this skeleton (or
/// a joint name is unknown), or when the pose gives no body frame (hips or head coincident).
/// Precondition: `pose` has skeleton.position_count() values.
[[nodiscard]] core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set,
                                                          const Skeleton& skeleton,
                                                          const HumanoidMap& roles,
                                                          std::span<const double> pose);

/// place_markers with the roles mapped at the rest pose and the markers placed there (a skeleton
/// whose rest pose is a standing figure, e.g. the CMU skeletons). Fails as map_humanoid and
/// place_markers do.
[[nodiscard]] core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set,
                                                          const Skeleton& skeleton);

/// place_markers on a motion (metres): the roles mapped at its first frame with `overrides`
/// (map_humanoid), the markers placed at standing_pose. Fails as those do.
[[nodiscard]] core::Result<PlacedMarkerSet> place_markers(const MarkerSet& set,
                                                          const Motion& motion,
                                                          const RoleOverrides& overrides = {});

}  // namespace kinema::skeleton
