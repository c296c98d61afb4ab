#include "kinema/skeleton/forward_kinematics.hpp"

#include <vector>

#include "articulation.hpp"

namespace kinema::skeleton {
namespace {

using namespace detail;

// c_from_a = c_from_b · b_from_a written out in scalars: everything is read before anything is
// written (the output may not alias, but the compiler cannot know), and no renormalisation.
inline void compose(const math::RigidTransform& c_from_b, const math::RigidTransform& b_from_a,
                    math::RigidTransform& c_from_a) noexcept {
  const double w = c_from_b.rotation.w(), x = c_from_b.rotation.x(), y = c_from_b.rotation.y(),
               z = c_from_b.rotation.z();
  const double bw = b_from_a.rotation.w(), bx = b_from_a.rotation.x(), by = b_from_a.rotation.y(),
               bz = b_from_a.rotation.z();
  const double vx = b_from_a.translation.x(), vy = b_from_a.translation.y(),
               vz = b_from_a.translation.z();
  // v' = v + 2w (q × v) + 2 q × (q × v)
  const double tx = 2.0 * (y * vz - z * vy), ty = 2.0 * (z * vx - x * vz),
               tz = 2.0 * (x * vy - y * vx);
  const double px = vx + w * tx + (y * tz - z * ty) + c_from_b.translation.x();
  const double py = vy + w * ty + (z * tx - x * tz) + c_from_b.translation.y();
  const double pz = vz + w * tz + (x * ty - y * tx) + c_from_b.translation.z();
  const double rw = w * bw - x * bx - y * by - z * bz;
  const double rx = w * bx + x * bw + y * bz - z * by;
  const double ry = w * by - x * bz + y * bw + z * bx;
  const double rz = w * bz + x * by - y * bx + z * bw;
  c_from_a.translation = math::Vec3(px, py, pz);
  c_from_a.rotation = math::Quat(rw, rx, ry, rz);
}

// 4×4 matrix of the articulation of joint k from axis–angle matrices: the reference path shares no
// quaternion code with the production pass.
math::Mat4 articulation_matrix(const Skeleton::Layout& L, std::size_t k, const double* v) {
  math::Mat4 m = math::Mat4::Identity();
  const auto rotation = [](const math::Vec3& axis, double angle) {
    math::Mat4 r = math::Mat4::Identity();
    r.topLeftCorner<3, 3>() = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    return r;
  };
  const auto translation = [](const math::Vec3& d) {
    math::Mat4 t = math::Mat4::Identity();
    t.topRightCorner<3, 1>() = d;
    return t;
  };
  switch (L.kind[k]) {
    case kRevolute:
      m = rotation(L.axis[k], v[0]);
      break;
    case kPrismatic:
      m = translation(v[0] * L.axis[k]);
      break;
    case kBall:
      m.topLeftCorner<3, 3>() = quat_from_values(v).toRotationMatrix();
      break;
    case kFree:
      m = translation(math::Vec3(v[0], v[1], v[2]));
      m.topLeftCorner<3, 3>() = quat_from_values(v + 3).toRotationMatrix();
      break;
    case kChannels: {
      const auto begin = static_cast<std::size_t>(L.channel_begin[k]);
      const auto end = static_cast<std::size_t>(L.channel_begin[k + 1]);
      math::Mat4 rotations = math::Mat4::Identity();
      math::Vec3 shift = math::Vec3::Zero();
      for (std::size_t c = begin; c < end; ++c) {
        const Channel& ch = L.channels[c];
        if (ch.kind == ChannelKind::kTranslation) {
          shift += v[c - begin] * ch.axis;
        } else {
          rotations = rotations * rotation(ch.axis, v[c - begin]);
        }
      }
      m = translation(shift) * rotations;
      break;
    }
    default:
      break;
  }
  return m;
}

}  // namespace

KINEMA_HOT_CLONES
void local_to_world(const Skeleton& skeleton, std::span<const math::RigidTransform> local,
                    std::span<math::RigidTransform> world) {
  KINEMA_ASSERT(local.size() == skeleton.joint_count() && world.size() == local.size(),
                "local_to_world: spans must have joint_count() entries");
  const std::size_t n = local.size();
  const std::int32_t* parent = skeleton.layout().parent.data();
  const std::int32_t* order = skeleton.layout().breadth_first.data();
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(order[i]);
    const std::int32_t p = parent[k];
    if (p < 0) {
      world[k] = local[k];
    } else {
      compose(world[static_cast<std::size_t>(p)], local[k], world[k]);
    }
  }
}

KINEMA_HOT_CLONES
void forward_kinematics(const Skeleton& skeleton, std::span<const double> q,
                        std::span<math::RigidTransform> world) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "forward_kinematics: q has the wrong size");
  KINEMA_ASSERT(world.size() == skeleton.joint_count(),
                "forward_kinematics: world has the wrong size");
  const auto& L = skeleton.layout();
  const std::size_t n = world.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(L.breadth_first[i]);
    const math::RigidTransform local = local_of(L, k, q.data() + L.position_begin[k]);
    const std::int32_t p = L.parent[k];
    if (p < 0) {
      world[k] = local;
    } else {
      compose(world[static_cast<std::size_t>(p)], local, world[k]);
    }
  }
}

void update_subtree(const Skeleton& skeleton, JointId root,
                    std::span<const math::RigidTransform> local,
                    std::span<math::RigidTransform> world) {
  KINEMA_ASSERT(local.size() == skeleton.joint_count() && world.size() == local.size(),
                "update_subtree: spans must have joint_count() entries");
  const auto end = static_cast<std::size_t>(skeleton.subtree_end(root).value());
  const std::int32_t* parent = skeleton.layout().parent.data();
  for (std::size_t k = root.index(); k < end; ++k) {
    const std::int32_t p = parent[k];
    if (p < 0) {
      world[k] = local[k];
    } else {
      compose(world[static_cast<std::size_t>(p)], local[k], world[k]);
    }
  }
}

void forward_kinematics_stack(const Skeleton& skeleton, std::span<const double> q,
                              std::span<math::Mat4> world) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(),
                "forward_kinematics_stack: q has the wrong size");
  KINEMA_ASSERT(world.size() == skeleton.joint_count(),
                "forward_kinematics_stack: world has the wrong size");
  const auto& L = skeleton.layout();
  // The lecture's traversal: visiting a joint multiplies the current matrix by the joint's offset
  // and articulation; before descending into each child the current matrix is pushed, and popped
  // again on the way back up, so siblings start from their parent's matrix.
  struct Visit {
    JointId joint;
    bool leaving;  // true: the matching pop of this joint's push
  };
  std::vector<math::Mat4, Eigen::aligned_allocator<math::Mat4>> stack;
  math::Mat4 current = math::Mat4::Identity();
  std::vector<Visit> todo;
  for (auto r : skeleton.roots()) {
    todo.push_back({r, true});
    todo.push_back({r, false});
    while (!todo.empty()) {
      const Visit v = todo.back();
      todo.pop_back();
      if (v.leaving) {
        current = stack.back();
        stack.pop_back();
        continue;
      }
      stack.push_back(current);  // push going down
      const std::size_t k = v.joint.index();
      math::Mat4 offset = math::Mat4::Identity();
      offset.topLeftCorner<3, 3>() = L.offset[k].rotation.toRotationMatrix();
      offset.topRightCorner<3, 1>() = L.offset[k].translation;
      const math::Mat4 motion =
          articulation_matrix(L, k, q.data() + skeleton.position_begin(v.joint));
      current = current * (L.before_offset[k] != 0 ? motion * offset : offset * motion);
      world[k] = current;
      const auto kids = skeleton.children(v.joint);
      for (auto c = kids.rbegin(); c != kids.rend(); ++c) {
        todo.push_back({*c, true});  // pop coming up
        todo.push_back({*c, false});
      }
    }
  }
}

}  // namespace kinema::skeleton
