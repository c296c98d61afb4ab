#pragma once
/// @file
/// Hierarchical skeletons: an editable `SkeletonDesc` (joints by name, in any order) is validated
/// once into an immutable `Skeleton` whose joints sit in a flat depth-first array (parent before
/// child, each subtree contiguous), so forward kinematics is one forward loop and needs no checks.
///
/// The pose vector q (the lecture's "pose as a vector") concatenates every joint's values in joint
/// order: `position_begin(j)` … `+ position_count(j)`. Velocities, Jacobian columns and steps use
/// the DOF layout `dof_begin(j)` … `+ dof_count(j)`; the two differ only for ball (4 vs 3) and free
/// (7 vs 6) joints.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/skeleton/joint.hpp"

namespace kinema::skeleton {

/// One joint of a description.
struct JointDesc {
  std::string name{};    ///< Unique, non-empty.
  std::string parent{};  ///< Name of the parent joint; empty for a root.
  /// parent_from_joint at rest, before (kAfterOffset) or after (kBeforeOffset) the articulation.
  /// Translation in metres (or file units), in the parent frame.
  math::RigidTransform offset{};
  Articulation articulation{FixedJoint{}};
  ArticulationPlacement placement = ArticulationPlacement::kAfterOffset;
  /// Per scalar DOF limits: empty (unlimited) or exactly dof_count entries. Not allowed on ball
  /// (use `cone`) or free joints.
  std::vector<DofLimit> limits{};
  /// Swing–twist limit; only on ball joints.
  std::optional<ConeLimit> cone{};
  /// A site: a leaf frame with no articulation that marks a point (a BVH End Site, a tool tip).
  bool is_site = false;
  /// Name of the articulation in the source (a URDF joint name); informational, may be empty.
  std::string articulation_name{};
};

/// An editable skeleton: joints in any order (parents referred to by name). One or more roots.
struct SkeletonDesc {
  std::vector<JointDesc> joints;
};

/// A validated, immutable skeleton. Cheap to copy (a few vectors); thread-safe to share.
class Skeleton {
 public:
  /// Validates `desc` and lays its joints out depth-first (roots and children in description
  /// order). Fails with kInvalidArgument naming the joint when: a name is empty or repeated, a
  /// parent is unknown, the parents form a cycle, an axis is not unit length (within 1e-9; zero or
  /// non-finite), an offset is not finite or its rotation not unit, limits have the wrong count or
  /// lower > upper or are NaN, a cone sits on a non-ball joint or has a bad axis, a site has an
  /// articulation or children, or there are no joints.
  [[nodiscard]] static core::Result<Skeleton> build(const SkeletonDesc& desc);

  /// Number of joints (sites included).
  [[nodiscard]] std::size_t joint_count() const noexcept { return parent_.size(); }
  /// Length of the pose vector q.
  [[nodiscard]] std::size_t position_count() const noexcept { return position_count_; }
  /// Number of degrees of freedom (velocity and Jacobian width).
  [[nodiscard]] std::size_t dof_count() const noexcept { return dof_count_; }

  /// The parent, or an invalid id for a root. Precondition: j valid and in range.
  [[nodiscard]] JointId parent(JointId j) const { return JointId{parent_[checked(j)]}; }
  /// One past the last joint of j's subtree: the subtree is [j, subtree_end(j)).
  [[nodiscard]] JointId subtree_end(JointId j) const { return JointId{subtree_end_[checked(j)]}; }
  /// Direct children, in order.
  [[nodiscard]] std::vector<JointId> children(JointId j) const;
  /// Roots, in order.
  [[nodiscard]] std::vector<JointId> roots() const;
  /// Depth: 0 for a root.
  [[nodiscard]] int depth(JointId j) const;

  [[nodiscard]] const std::string& name(JointId j) const { return desc_.joints[checked(j)].name; }
  /// The joint called `name`, or an invalid id. O(log n).
  [[nodiscard]] JointId find(std::string_view name) const;
  /// The description of joint j (in built order).
  [[nodiscard]] const JointDesc& joint(JointId j) const { return desc_.joints[checked(j)]; }
  /// The description, joints in built (depth-first) order: build(description()) gives the same
  /// skeleton.
  [[nodiscard]] const SkeletonDesc& description() const noexcept { return desc_; }

  [[nodiscard]] int position_begin(JointId j) const { return position_begin_[checked(j)]; }
  [[nodiscard]] int position_count(JointId j) const {
    return position_begin_[checked(j) + 1] - position_begin_[j.index()];
  }
  [[nodiscard]] int dof_begin(JointId j) const { return dof_begin_[checked(j)]; }
  [[nodiscard]] int dof_count(JointId j) const {
    return dof_begin_[checked(j) + 1] - dof_begin_[j.index()];
  }
  /// The joint owning velocity DOF `dof` (0 ≤ dof < dof_count()).
  [[nodiscard]] JointId joint_of_dof(int dof) const;
  /// A readable name for DOF `dof`: "Hips/Xrotation", "panda_joint1", "root/ty", "neck/wx".
  [[nodiscard]] std::string dof_name(int dof) const;
  /// Limits of each scalar DOF (infinite where unlimited); dof_count() entries. Ball and free
  /// DOFs are unlimited here (cones are in joint(j).cone).
  [[nodiscard]] std::span<const DofLimit> dof_limits() const noexcept { return dof_limits_; }

  /// Distance from the parent's origin to the joint's origin at rest (the bone length; 0 for a
  /// root), in metres or file units.
  [[nodiscard]] double bone_length(JointId j) const { return joint(j).offset.translation.norm(); }
  /// Joints from `from` to `to` along the tree, both included, passing through their lowest common
  /// ancestor; empty when they are in different trees.
  [[nodiscard]] std::vector<JointId> chain(JointId from, JointId to) const;
  /// mask[i] true for every joint i in j's subtree (j included); joint_count() entries.
  [[nodiscard]] std::vector<bool> subtree_mask(JointId j) const;
  /// True when `ancestor` is j or lies on the path from j to its root.
  [[nodiscard]] bool is_ancestor(JointId ancestor, JointId j) const;

  /// Internal layout used by the kinematics (flat per-joint arrays; see src/skeleton/).
  struct Layout {
    std::vector<std::int32_t> kind;                   ///< Articulation variant index.
    std::vector<math::RigidTransform> offset;         ///< Rest offsets.
    std::vector<math::Vec3> axis;                     ///< Revolute/prismatic axis.
    std::vector<std::uint8_t> before_offset;          ///< Placement == kBeforeOffset.
    std::vector<std::uint8_t> offset_is_translation;  ///< Offset rotation is exactly the identity.
    std::vector<std::int32_t> channel_begin;          ///< Into `channels`; joint_count()+1 entries.
    std::vector<Channel> channels;  ///< All channel joints' channels, in joint order.
    /// Per channel: 0, 1, 2 for +x, +y, +z; 3, 4, 5 for −x, −y, −z; −1 for another axis.
    std::vector<std::int8_t> channel_axis;
    std::vector<std::int8_t> revolute_axis;    ///< Per joint, the same code for a revolute axis.
    std::vector<std::int32_t> parent;          ///< Parent index, −1 for a root.
    std::vector<std::int32_t> position_begin;  ///< Start of each joint's values in q.
    /// Joints by depth (all roots, then all their children, …): a parent still comes first, but
    /// neighbours in this order are independent, so the processor overlaps their arithmetic
    /// instead of waiting for each parent just computed (depth-first order makes every next
    /// joint depend on the previous one).
    std::vector<std::int32_t> breadth_first;
  };
  [[nodiscard]] const Layout& layout() const noexcept { return layout_; }

 private:
  [[nodiscard]] std::size_t checked(JointId j) const;

  SkeletonDesc desc_;
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> subtree_end_;
  std::vector<std::int32_t> position_begin_;  // joint_count()+1 entries
  std::vector<std::int32_t> dof_begin_;       // joint_count()+1 entries
  std::vector<DofLimit> dof_limits_;
  std::vector<std::pair<std::string, std::int32_t>> by_name_;  // sorted by name
  Layout layout_;
  std::size_t position_count_ = 0;
  std::size_t dof_count_ = 0;
};

}  // namespace kinema::skeleton
