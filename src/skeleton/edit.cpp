#include "kinema/skeleton/edit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::skeleton {
namespace {

using core::ErrorCode;
using core::make_error;

// Sets `inverse` to the articulation undoing the joint's with the same values, or fails naming the
// joint. (An out-parameter rather than Result<Articulation>: GCC 12 under the sanitizers reports
// the variant inside a Result as maybe-uninitialised.)
core::Result<void> invert_articulation(const JointDesc& joint, Articulation& inverse) {
  const Articulation& a = joint.articulation;
  if (const auto* r = std::get_if<RevoluteJoint>(&a)) {
    inverse = RevoluteJoint{-r->axis};
    return core::ok();
  }
  if (const auto* p = std::get_if<PrismaticJoint>(&a)) {
    inverse = PrismaticJoint{-p->axis};
    return core::ok();
  }
  if (std::holds_alternative<FixedJoint>(a)) {
    inverse = FixedJoint{};
    return core::ok();
  }
  if (const auto* c = std::get_if<ChannelJoint>(&a)) {
    const bool any_translation =
        std::any_of(c->channels.begin(), c->channels.end(),
                    [](const Channel& ch) { return ch.kind == ChannelKind::kTranslation; });
    const bool any_rotation =
        std::any_of(c->channels.begin(), c->channels.end(),
                    [](const Channel& ch) { return ch.kind == ChannelKind::kRotation; });
    if (any_translation && any_rotation) {
      return make_error(
          ErrorCode::kUnsupported,
          fmt::format("joint '{}' mixes translation and rotation channels; re-rooting through it "
                      "would need an articulation kinema does not have",
                      joint.name));
    }
    ChannelJoint reversed;
    for (auto ch = c->channels.rbegin(); ch != c->channels.rend(); ++ch)
      reversed.channels.push_back({ch->kind, -ch->axis});
    inverse = std::move(reversed);
    return core::ok();
  }
  return make_error(
      ErrorCode::kUnsupported,
      fmt::format("joint '{}' is a ball or free joint; re-rooting through it is not supported",
                  joint.name));
}

std::vector<DofLimit> reversed_limits(const JointDesc& joint) {
  std::vector<DofLimit> limits = joint.limits;
  if (std::holds_alternative<ChannelJoint>(joint.articulation))
    std::reverse(limits.begin(), limits.end());
  return limits;
}

// Rest-pose world transforms of a built skeleton.
std::vector<math::RigidTransform> rest_world(const Skeleton& s) {
  std::vector<math::RigidTransform> world(s.joint_count());
  const std::vector<double> q = rest_pose(s);
  forward_kinematics(s, q, world);
  return world;
}

}  // namespace

core::Result<SkeletonDesc> reroot(const SkeletonDesc& desc, std::string_view new_root) {
  auto built = Skeleton::build(desc);
  if (!built) return built.error();
  const Skeleton& s = *built;
  const JointId target = s.find(new_root);
  if (!target.valid()) {
    return core::invalid_argument(fmt::format("there is no joint '{}' to re-root at", new_root));
  }
  if (s.joint(target).is_site) {
    return core::invalid_argument(fmt::format("'{}' is a site and cannot be a root", new_root));
  }
  JointId old_root = target;
  while (s.parent(old_root).valid()) old_root = s.parent(old_root);
  if (old_root == target) return s.description();
  const std::vector<JointId> path = s.chain(old_root, target);  // old_root … target
  const std::vector<math::RigidTransform> world = rest_world(s);

  SkeletonDesc out = s.description();
  auto& joints = out.joints;
  const auto at = [&](JointId j) -> JointDesc& { return joints[j.index()]; };
  const JointDesc old_root_desc = s.joint(old_root);
  // Walk the path from the new root up: joint path[i] (i < last) becomes the child of path[i + 1]
  // through the reversed edge that used to be path[i + 1]'s.
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const JointDesc& edge = s.joint(path[i + 1]);
    JointDesc& child = at(path[i]);
    KINEMA_TRY(invert_articulation(edge, child.articulation));
    child.parent = edge.name;
    child.offset = edge.offset.inverse();
    child.placement = edge.placement == ArticulationPlacement::kAfterOffset
                          ? ArticulationPlacement::kBeforeOffset
                          : ArticulationPlacement::kAfterOffset;
    child.limits = reversed_limits(edge);
    child.cone.reset();
    child.articulation_name = edge.articulation_name;
  }
  JointDesc& root = at(target);
  root.parent.clear();
  root.offset = world[target.index()];
  root.articulation = old_root_desc.articulation;
  root.placement = ArticulationPlacement::kAfterOffset;
  root.limits = old_root_desc.limits;
  root.cone = old_root_desc.cone;
  root.articulation_name = old_root_desc.articulation_name;
  // Put the new root where the old root stood so tree order is kept.
  std::rotate(joints.begin() + static_cast<std::ptrdiff_t>(old_root.index()),
              joints.begin() + static_cast<std::ptrdiff_t>(target.index()),
              joints.begin() + static_cast<std::ptrdiff_t>(target.index()) + 1);
  return out;
}

core::Result<SkeletonDesc> extract_subtree(const SkeletonDesc& desc, std::string_view joint) {
  auto built = Skeleton::build(desc);
  if (!built) return built.error();
  const Skeleton& s = *built;
  const JointId top = s.find(joint);
  if (!top.valid()) return core::invalid_argument(fmt::format("there is no joint '{}'", joint));
  const JointDesc& top_desc = s.joint(top);
  const JointId parent = s.parent(top);
  if (parent.valid() && top_desc.placement == ArticulationPlacement::kBeforeOffset) {
    return make_error(
        ErrorCode::kUnsupported,
        fmt::format("joint '{}' turns about its parent's origin; it cannot become a root", joint));
  }
  const std::vector<math::RigidTransform> world = rest_world(s);
  SkeletonDesc out;
  const auto end = static_cast<std::size_t>(s.subtree_end(top).value());
  for (std::size_t k = top.index(); k < end; ++k) out.joints.push_back(s.description().joints[k]);
  out.joints.front().parent.clear();
  if (parent.valid()) out.joints.front().offset = world[parent.index()] * top_desc.offset;
  return out;
}

}  // namespace kinema::skeleton
