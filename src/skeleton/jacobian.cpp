#include "kinema/skeleton/jacobian.hpp"

#include <fmt/format.h>

#include <cmath>

#include "articulation.hpp"

namespace kinema::skeleton {
namespace {

using namespace detail;
using Column = Eigen::Matrix<double, 6, 1>;

// The articulation frame F of joint k in the world: the frame its articulation acts in.
math::RigidTransform articulation_frame(const Skeleton& s,
                                        std::span<const math::RigidTransform> world,
                                        std::size_t k) {
  const auto& L = s.layout();
  const std::int32_t p = L.parent[k];
  if (p < 0) return L.before_offset[k] != 0 ? math::RigidTransform{} : L.offset[k];
  const math::RigidTransform& parent = world[static_cast<std::size_t>(p)];
  return L.before_offset[k] != 0 ? parent : parent * L.offset[k];
}

[[gnu::always_inline]] inline Column rotation_column(const math::Vec3& axis,
                                                     const math::Vec3& origin,
                                                     const math::Vec3& point) {
  Column c;
  c.head<3>() = axis.cross(point - origin);
  c.tail<3>() = axis;
  return c;
}

[[gnu::always_inline]] inline Column translation_column(const math::Vec3& direction) {
  Column c;
  c.head<3>() = direction;
  c.tail<3>().setZero();
  return c;
}

// Column for local DOF d of joint k whose articulation frame is F, for a point at `point` (world).
Column dof_column(const Skeleton& s, std::span<const double> q, const math::RigidTransform& F,
                  std::size_t k, int d, const math::Vec3& point) {
  const auto& L = s.layout();
  const double* v = q.data() + L.position_begin[k];
  switch (L.kind[k]) {
    case kRevolute:
      return rotation_column(F.rotation * L.axis[k], F.translation, point);
    case kPrismatic:
      return translation_column(F.rotation * L.axis[k]);
    case kBall: {
      const math::Quat g = F.rotation * quat_from_values(v);
      return rotation_column(g * math::Vec3::Unit(d), F.translation, point);
    }
    case kFree: {
      if (d < 3) return translation_column(F.rotation * math::Vec3::Unit(d));
      const math::Vec3 origin = F.apply(math::Vec3(v[0], v[1], v[2]));
      const math::Quat g = F.rotation * quat_from_values(v + 3);
      return rotation_column(g * math::Vec3::Unit(d - 3), origin, point);
    }
    case kChannels: {
      const auto begin = static_cast<std::size_t>(L.channel_begin[k]);
      const auto end = static_cast<std::size_t>(L.channel_begin[k + 1]);
      const Channel& target = L.channels[begin + static_cast<std::size_t>(d)];
      if (target.kind == ChannelKind::kTranslation)
        return translation_column(F.rotation * target.axis);
      math::Vec3 shift = math::Vec3::Zero();
      for (std::size_t c = begin; c < end; ++c) {
        if (L.channels[c].kind == ChannelKind::kTranslation)
          shift += v[c - begin] * L.channels[c].axis;
      }
      math::Quat before = F.rotation;  // rotations of the channels listed before d
      for (std::size_t c = begin; c < begin + static_cast<std::size_t>(d); ++c) {
        if (L.channels[c].kind == ChannelKind::kRotation)
          before = before * axis_rotation(L.channels[c].axis, v[c - begin]);
      }
      return rotation_column(before * target.axis, F.apply(shift), point);
    }
    default:
      return Column::Zero();
  }
}

// Column for local DOF d of joint k. A revolute, prismatic or ball joint turning after its offset
// leaves its own origin (and a revolute its axis) where the articulation frame has them, so those
// are read off world_from_joint; the rest go through the articulation frame.
[[gnu::always_inline]] inline Column column_of(const Skeleton& s, std::span<const double> q,
                                               std::span<const math::RigidTransform> world,
                                               std::size_t k, int d, const math::Vec3& point) {
  const auto& L = s.layout();
  if (L.before_offset[k] == 0) {
    const math::RigidTransform& W = world[k];
    switch (L.kind[k]) {
      case kRevolute:
        return rotation_column(W.rotation * L.axis[k], W.translation, point);
      case kPrismatic:
        return translation_column(W.rotation * L.axis[k]);
      case kBall:
        return rotation_column(W.rotation * math::Vec3::Unit(d), W.translation, point);
      default:
        break;
    }
  }
  return dof_column(s, q, articulation_frame(s, world, k), k, d, point);
}

}  // namespace

KINEMA_HOT_CLONES
void jacobian(const Skeleton& skeleton, std::span<const double> q,
              std::span<const math::RigidTransform> world, JointId j,
              const math::Vec3& point_in_joint, Eigen::Ref<Jacobian> out) {
  KINEMA_ASSERT(q.size() == skeleton.position_count() && world.size() == skeleton.joint_count(),
                "jacobian: q or world has the wrong size");
  KINEMA_ASSERT(out.cols() == static_cast<Eigen::Index>(skeleton.dof_count()),
                "jacobian: out must be 6 × dof_count()");
  KINEMA_ASSERT(j.valid() && j.index() < skeleton.joint_count(), "jacobian: joint out of range");
  out.setZero();
  const math::Vec3 point = world[j.index()].apply(point_in_joint);
  const auto& L = skeleton.layout();
  for (std::int32_t a = j.value(); a >= 0; a = L.parent[static_cast<std::size_t>(a)]) {
    const JointId joint{a};
    const int count = skeleton.dof_count(joint);
    if (count == 0) continue;
    const int begin = skeleton.dof_begin(joint);
    for (int d = 0; d < count; ++d)
      out.col(begin + d) = column_of(skeleton, q, world, joint.index(), d, point);
  }
}

void jacobian(const Skeleton& skeleton, std::span<const double> q,
              std::span<const math::RigidTransform> world, JointId j,
              const math::Vec3& point_in_joint, std::span<const int> dofs,
              Eigen::Ref<Jacobian> out) {
  KINEMA_ASSERT(q.size() == skeleton.position_count() && world.size() == skeleton.joint_count(),
                "jacobian: q or world has the wrong size");
  KINEMA_ASSERT(out.cols() == static_cast<Eigen::Index>(dofs.size()),
                "jacobian: out must be 6 × dofs.size()");
  KINEMA_ASSERT(j.valid() && j.index() < skeleton.joint_count(), "jacobian: joint out of range");
  const math::Vec3 point = world[j.index()].apply(point_in_joint);
  for (std::size_t c = 0; c < dofs.size(); ++c) {
    const JointId owner = skeleton.joint_of_dof(dofs[c]);
    if (!skeleton.is_ancestor(owner, j)) {
      out.col(static_cast<Eigen::Index>(c)).setZero();
      continue;
    }
    out.col(static_cast<Eigen::Index>(c)) =
        column_of(skeleton, q, world, owner.index(), dofs[c] - skeleton.dof_begin(owner), point);
  }
}

core::Result<math::Vec3> center_of_mass(const Skeleton& skeleton,
                                        std::span<const math::RigidTransform> world,
                                        std::span<const SegmentMass> segments) {
  KINEMA_ASSERT(world.size() == skeleton.joint_count(), "center_of_mass: world has the wrong size");
  double total = 0.0;
  math::Vec3 moment = math::Vec3::Zero();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const SegmentMass& s = segments[i];
    if (!s.joint.valid() || s.joint.index() >= skeleton.joint_count()) {
      return core::invalid_argument(
          fmt::format("segment {} names no joint of the skeleton", i + 1));
    }
    if (!std::isfinite(s.mass) || s.mass < 0.0 || !s.center_in_joint.allFinite()) {
      return core::invalid_argument(
          fmt::format("segment {} (joint '{}') has a negative or non-finite mass or centre", i + 1,
                      skeleton.name(s.joint)));
    }
    total += s.mass;
    moment += s.mass * world[s.joint.index()].apply(s.center_in_joint);
  }
  if (!(total > 0.0)) {
    return core::invalid_argument("the segments' total mass is not positive");
  }
  return math::Vec3(moment / total);
}

}  // namespace kinema::skeleton
