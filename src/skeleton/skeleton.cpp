#include "kinema/skeleton/skeleton.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <type_traits>

namespace kinema::skeleton {
namespace {

constexpr double kUnitTolerance = 1e-9;

bool unit_axis(const math::Vec3& axis) {
  return axis.allFinite() && std::abs(axis.norm() - 1.0) <= kUnitTolerance;
}

std::string joint_label(const JointDesc& joint) { return fmt::format("joint '{}'", joint.name); }

// Checks one joint's own data (not its place in the tree).
core::Result<void> validate_joint(const JointDesc& joint) {
  const auto bad = [&](const std::string& why) {
    return core::invalid_argument(fmt::format("{} {}", joint_label(joint), why));
  };
  if (!joint.offset.translation.allFinite()) return bad("has a non-finite offset translation");
  if (!joint.offset.rotation.coeffs().allFinite() ||
      std::abs(joint.offset.rotation.norm() - 1.0) > kUnitTolerance) {
    return bad("has an offset rotation that is not a unit quaternion");
  }
  const int dofs = dof_count(joint.articulation);
  if (const auto* r = std::get_if<RevoluteJoint>(&joint.articulation); r && !unit_axis(r->axis)) {
    return bad("has a revolute axis that is not a unit vector");
  }
  if (const auto* p = std::get_if<PrismaticJoint>(&joint.articulation); p && !unit_axis(p->axis)) {
    return bad("has a prismatic axis that is not a unit vector");
  }
  if (const auto* c = std::get_if<ChannelJoint>(&joint.articulation)) {
    for (std::size_t i = 0; i < c->channels.size(); ++i) {
      if (!unit_axis(c->channels[i].axis)) {
        return bad(fmt::format("has channel {} with an axis that is not a unit vector", i + 1));
      }
    }
  }
  const bool ball = std::holds_alternative<BallJoint>(joint.articulation);
  const bool free = std::holds_alternative<FreeJoint>(joint.articulation);
  if (!joint.limits.empty()) {
    if (ball || free)
      return bad("has per-DOF limits, which ball and free joints do not take (use a cone)");
    if (static_cast<int>(joint.limits.size()) != dofs) {
      return bad(fmt::format("has {} limits for {} degrees of freedom", joint.limits.size(), dofs));
    }
    for (const DofLimit& limit : joint.limits) {
      if (std::isnan(limit.lower) || std::isnan(limit.upper) || limit.lower > limit.upper) {
        return bad(
            fmt::format("has a limit [{}, {}] that is not an interval", limit.lower, limit.upper));
      }
    }
  }
  if (joint.cone) {
    if (!ball) return bad("has a cone limit but is not a ball joint");
    const ConeLimit& cone = *joint.cone;
    if (!unit_axis(cone.twist_axis)) return bad("has a cone twist axis that is not a unit vector");
    if (!(cone.max_swing >= 0.0) || !(cone.min_twist <= cone.max_twist) ||
        !std::isfinite(cone.max_swing) || !std::isfinite(cone.min_twist) ||
        !std::isfinite(cone.max_twist)) {
      return bad("has a cone limit with a negative swing or an empty twist range");
    }
  }
  if (joint.is_site && !std::holds_alternative<FixedJoint>(joint.articulation)) {
    return bad("is a site but has an articulation");
  }
  return core::ok();
}

}  // namespace

int position_count(const Articulation& articulation) noexcept {
  return std::visit(
      [](const auto& a) -> int {
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, FixedJoint>) return 0;
        if constexpr (std::is_same_v<T, RevoluteJoint> || std::is_same_v<T, PrismaticJoint>)
          return 1;
        if constexpr (std::is_same_v<T, BallJoint>) return 4;
        if constexpr (std::is_same_v<T, FreeJoint>) return 7;
        if constexpr (std::is_same_v<T, ChannelJoint>) return static_cast<int>(a.channels.size());
      },
      articulation);
}

int dof_count(const Articulation& articulation) noexcept {
  if (std::holds_alternative<BallJoint>(articulation)) return 3;
  if (std::holds_alternative<FreeJoint>(articulation)) return 6;
  return position_count(articulation);
}

namespace {

using NameIndex = std::map<std::string, std::size_t, std::less<>>;

// Joint names to description indices, after checking each joint's own data.
core::Result<NameIndex> index_joints(const SkeletonDesc& desc) {
  const std::size_t n = desc.joints.size();
  if (n == 0) return core::invalid_argument("a skeleton needs at least one joint");
  if (n > static_cast<std::size_t>(1) << 24) {
    return core::invalid_argument("a skeleton may have at most 16777216 joints");
  }
  NameIndex index;
  for (std::size_t i = 0; i < n; ++i) {
    const JointDesc& joint = desc.joints[i];
    if (joint.name.empty()) {
      return core::invalid_argument(fmt::format("joint {} has an empty name", i + 1));
    }
    if (!index.emplace(joint.name, i).second) {
      return core::invalid_argument(fmt::format("two joints are called '{}'", joint.name));
    }
    KINEMA_TRY(validate_joint(joint));
  }
  return index;
}

// The description indices in depth-first preorder, roots and children in description order;
// fails on an unknown parent, a site as parent, or a cycle of parents.
core::Result<std::vector<std::size_t>> depth_first_order(const SkeletonDesc& desc,
                                                         const NameIndex& index) {
  const std::size_t n = desc.joints.size();
  std::vector<std::vector<std::size_t>> children(n);
  std::vector<std::size_t> roots;
  for (std::size_t i = 0; i < n; ++i) {
    const JointDesc& joint = desc.joints[i];
    if (joint.parent.empty()) {
      roots.push_back(i);
      continue;
    }
    const auto it = index.find(joint.parent);
    if (it == index.end()) {
      return core::invalid_argument(
          fmt::format("{} has an unknown parent '{}'", joint_label(joint), joint.parent));
    }
    if (desc.joints[it->second].is_site) {
      return core::invalid_argument(fmt::format("{} has the site '{}' as parent; sites are leaves",
                                                joint_label(joint), joint.parent));
    }
    children[it->second].push_back(i);
  }
  std::vector<std::size_t> order;
  order.reserve(n);
  std::vector<std::size_t> stack;
  for (auto r = roots.rbegin(); r != roots.rend(); ++r) stack.push_back(*r);
  while (!stack.empty()) {
    const std::size_t i = stack.back();
    stack.pop_back();
    order.push_back(i);
    for (auto c = children[i].rbegin(); c != children[i].rend(); ++c) stack.push_back(*c);
  }
  if (order.size() != n) {
    std::vector<bool> seen(n, false);
    for (const std::size_t i : order) seen[i] = true;
    const auto lost =
        static_cast<std::size_t>(std::find(seen.begin(), seen.end(), false) - seen.begin());
    return core::invalid_argument(fmt::format("{} is part of a cycle of parents (no root above it)",
                                              joint_label(desc.joints[lost])));
  }
  return order;
}

// 0, 1, 2 for +x, +y, +z; 3, 4, 5 for −x, −y, −z; −1 for another axis.
std::int8_t axis_code(const math::Vec3& axis) {
  std::int8_t code = -1;
  for (int a = 0; a < 3; ++a) {
    if (axis == math::Vec3::Unit(a)) code = static_cast<std::int8_t>(a);
    if (axis == -math::Vec3::Unit(a)) code = static_cast<std::int8_t>(a + 3);
  }
  return code;
}

// Joint k's entries of the kinematics layout (its offset, `kept`, already normalised).
void lay_out_joint(const JointDesc& joint, const math::RigidTransform& kept, std::size_t k,
                   Skeleton::Layout& L) {
  L.kind[k] = static_cast<std::int32_t>(joint.articulation.index());
  L.offset[k] = kept;
  L.before_offset[k] = joint.placement == ArticulationPlacement::kBeforeOffset ? 1 : 0;
  L.offset_is_translation[k] = kept.rotation.coeffs() == math::Quat::Identity().coeffs() ? 1 : 0;
  L.channel_begin[k] = static_cast<std::int32_t>(L.channels.size());
  L.revolute_axis.push_back(-1);
  if (const auto* r = std::get_if<RevoluteJoint>(&joint.articulation)) {
    L.axis[k] = r->axis.normalized();
    L.revolute_axis.back() = axis_code(L.axis[k]);
  }
  if (const auto* p = std::get_if<PrismaticJoint>(&joint.articulation))
    L.axis[k] = p->axis.normalized();
  if (const auto* c = std::get_if<ChannelJoint>(&joint.articulation)) {
    for (Channel ch : c->channels) {
      ch.axis.normalize();
      L.channels.push_back(ch);
      L.channel_axis.push_back(axis_code(ch.axis));
    }
  }
}

// Depth of each joint (0 for a root); `parent` in preorder (parents first).
std::vector<int> depths(const std::vector<std::int32_t>& parent) {
  std::vector<int> depth(parent.size(), 0);
  for (std::size_t k = 0; k < parent.size(); ++k)
    depth[k] = parent[k] < 0 ? 0 : depth[static_cast<std::size_t>(parent[k])] + 1;
  return depth;
}

// Joints by depth, stable: all roots, then all their children, … (Layout::breadth_first).
std::vector<std::int32_t> breadth_first_order(const std::vector<std::int32_t>& parent) {
  const std::size_t n = parent.size();
  std::vector<std::int32_t> order_by_depth(n);
  for (std::size_t k = 0; k < n; ++k) order_by_depth[k] = static_cast<std::int32_t>(k);
  const std::vector<int> joint_depth = depths(parent);
  std::stable_sort(
      order_by_depth.begin(), order_by_depth.end(), [&](std::int32_t a, std::int32_t b) {
        return joint_depth[static_cast<std::size_t>(a)] < joint_depth[static_cast<std::size_t>(b)];
      });
  return order_by_depth;
}

// Subtree ends: in preorder, a subtree ends where the next joint of lower or equal depth starts.
std::vector<std::int32_t> subtree_ends(const std::vector<std::int32_t>& parent) {
  const std::size_t n = parent.size();
  std::vector<std::int32_t> end(n);
  const std::vector<int> depth = depths(parent);
  std::vector<std::size_t> open;
  for (std::size_t k = 0; k <= n; ++k) {
    const int d = k < n ? depth[k] : -1;
    while (!open.empty() && depth[open.back()] >= d) {
      end[open.back()] = static_cast<std::int32_t>(k);
      open.pop_back();
    }
    if (k < n) open.push_back(k);
  }
  return end;
}

}  // namespace

core::Result<Skeleton> Skeleton::build(const SkeletonDesc& desc) {
  const auto index = index_joints(desc);
  if (!index) return index.error();
  const auto order = depth_first_order(desc, *index);
  if (!order) return order.error();
  const std::size_t n = desc.joints.size();
  std::vector<std::int32_t> built_index(n);
  for (std::size_t k = 0; k < n; ++k) built_index[(*order)[k]] = static_cast<std::int32_t>(k);

  Skeleton s;
  s.desc_.joints.reserve(n);
  s.parent_.resize(n);
  s.position_begin_.resize(n + 1);
  s.dof_begin_.resize(n + 1);
  Layout& L = s.layout_;
  L.kind.resize(n);
  L.offset.resize(n);
  L.axis.assign(n, math::Vec3::Zero());
  L.before_offset.resize(n);
  L.offset_is_translation.resize(n);
  L.channel_begin.resize(n + 1);
  int q_at = 0;
  int v_at = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const JointDesc& joint = desc.joints[(*order)[k]];
    s.desc_.joints.push_back(joint);
    JointDesc& kept = s.desc_.joints.back();
    kept.offset.rotation.normalize();
    s.parent_[k] = joint.parent.empty() ? -1 : built_index[index->find(joint.parent)->second];
    s.position_begin_[k] = q_at;
    s.dof_begin_[k] = v_at;
    q_at += skeleton::position_count(joint.articulation);
    v_at += skeleton::dof_count(joint.articulation);
    lay_out_joint(joint, kept.offset, k, L);
    const int dofs = skeleton::dof_count(joint.articulation);
    for (int d = 0; d < dofs; ++d) {
      s.dof_limits_.push_back(joint.limits.empty() ? DofLimit{}
                                                   : joint.limits[static_cast<std::size_t>(d)]);
    }
  }
  s.position_begin_[n] = q_at;
  s.dof_begin_[n] = v_at;
  L.channel_begin[n] = static_cast<std::int32_t>(L.channels.size());
  L.parent = s.parent_;
  L.breadth_first = breadth_first_order(s.parent_);
  L.position_begin = s.position_begin_;
  s.position_count_ = static_cast<std::size_t>(q_at);
  s.dof_count_ = static_cast<std::size_t>(v_at);
  s.subtree_end_ = subtree_ends(s.parent_);
  s.by_name_.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    s.by_name_.emplace_back(s.desc_.joints[k].name, static_cast<std::int32_t>(k));
  std::sort(s.by_name_.begin(), s.by_name_.end());
  return s;
}

std::size_t Skeleton::checked(JointId j) const {
  KINEMA_ASSERT(j.valid() && j.index() < parent_.size(), "joint id out of range");
  return j.index();
}

std::vector<JointId> Skeleton::children(JointId j) const {
  std::vector<JointId> out;
  const auto end = static_cast<std::size_t>(subtree_end_[checked(j)]);
  for (std::size_t k = j.index() + 1; k < end; k = static_cast<std::size_t>(subtree_end_[k])) {
    out.emplace_back(static_cast<std::int32_t>(k));
  }
  return out;
}

std::vector<JointId> Skeleton::roots() const {
  std::vector<JointId> out;
  for (std::size_t k = 0; k < parent_.size(); k = static_cast<std::size_t>(subtree_end_[k])) {
    out.emplace_back(static_cast<std::int32_t>(k));
  }
  return out;
}

int Skeleton::depth(JointId j) const {
  int d = 0;
  for (std::int32_t k = parent_[checked(j)]; k >= 0; k = parent_[static_cast<std::size_t>(k)]) ++d;
  return d;
}

JointId Skeleton::find(std::string_view name) const {
  const auto it =
      std::lower_bound(by_name_.begin(), by_name_.end(), name,
                       [](const auto& entry, std::string_view key) { return entry.first < key; });
  if (it == by_name_.end() || it->first != name) return JointId::invalid();
  return JointId{it->second};
}

JointId Skeleton::joint_of_dof(int dof) const {
  KINEMA_ASSERT(dof >= 0 && static_cast<std::size_t>(dof) < dof_count_, "DOF index out of range");
  const auto it = std::upper_bound(dof_begin_.begin(), dof_begin_.end() - 1, dof);
  return JointId{static_cast<std::int32_t>(it - dof_begin_.begin() - 1)};
}

std::string Skeleton::dof_name(int dof) const {
  const JointId j = joint_of_dof(dof);
  const JointDesc& joint = desc_.joints[j.index()];
  const int k = dof - dof_begin_[j.index()];
  const std::string& base = joint.articulation_name.empty() ? joint.name : joint.articulation_name;
  static constexpr const char* kAxisNames[] = {"X", "Y", "Z"};
  return std::visit(
      [&](const auto& a) -> std::string {
        using T = std::decay_t<decltype(a)>;
        if constexpr (std::is_same_v<T, BallJoint>) return fmt::format("{}/w{}", base, "xyz"[k]);
        if constexpr (std::is_same_v<T, FreeJoint>) {
          return fmt::format("{}/{}{}", base, k < 3 ? 't' : 'w', "xyz"[k % 3]);
        }
        if constexpr (std::is_same_v<T, ChannelJoint>) {
          const Channel& c = a.channels[static_cast<std::size_t>(k)];
          int axis = 0;
          c.axis.cwiseAbs().maxCoeff(&axis);
          const bool coordinate = std::abs(std::abs(c.axis[axis]) - 1.0) < 1e-12;
          const char* sign = coordinate && c.axis[axis] < 0 ? "-" : "";
          const char* kind = c.kind == ChannelKind::kRotation ? "rotation" : "position";
          if (!coordinate) return fmt::format("{}/channel{}", base, k + 1);
          return fmt::format("{}/{}{}{}", base, sign, kAxisNames[axis], kind);
        }
        return base;
      },
      joint.articulation);
}

std::vector<JointId> Skeleton::chain(JointId from, JointId to) const {
  (void)checked(from);
  (void)checked(to);
  std::vector<JointId> up;    // from → ancestor
  std::vector<JointId> down;  // to → ancestor (reversed later)
  std::int32_t a = from.value();
  std::int32_t b = to.value();
  // In preorder a parent has a smaller index, so walk the larger index up until they meet.
  while (a != b && a >= 0 && b >= 0) {
    if (a > b) {
      up.emplace_back(a);
      a = parent_[static_cast<std::size_t>(a)];
    } else {
      down.emplace_back(b);
      b = parent_[static_cast<std::size_t>(b)];
    }
  }
  if (a != b) return {};
  up.emplace_back(a);
  up.insert(up.end(), down.rbegin(), down.rend());
  return up;
}

std::vector<bool> Skeleton::subtree_mask(JointId j) const {
  std::vector<bool> mask(parent_.size(), false);
  for (std::size_t k = checked(j); k < static_cast<std::size_t>(subtree_end_[j.index()]); ++k)
    mask[k] = true;
  return mask;
}

bool Skeleton::is_ancestor(JointId ancestor, JointId j) const {
  return checked(ancestor) <= checked(j) &&
         j.index() < static_cast<std::size_t>(subtree_end_[ancestor.index()]);
}

}  // namespace kinema::skeleton
