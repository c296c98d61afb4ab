#include "kinema/skeleton/pose.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "articulation.hpp"

#include "kinema/math/axis_angle.hpp"
#include "kinema/math/interpolation.hpp"
#include "kinema/math/swing_twist.hpp"

namespace kinema::skeleton {
namespace {

using namespace detail;

std::size_t size_of(const Skeleton& s, JointId j) {
  return static_cast<std::size_t>(s.position_count(j));
}

void write_quat(const math::Quat& q, double* out) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

// The articulation A of joint k that produces `local`.
math::RigidTransform articulation_of(const Skeleton::Layout& L, std::size_t k,
                                     const math::RigidTransform& local) {
  return L.before_offset[k] != 0 ? local * L.offset[k].inverse() : L.offset[k].inverse() * local;
}

// A ball joint's rotation split about its cone's twist axis: the swing (w ≥ 0), the swing angle in
// [0, π] and the twist angle in (−π, π].
struct ConeAngles {
  math::Quat swing;
  double swing_angle;
  double twist_angle;
};

ConeAngles cone_angles(const double* values, const ConeLimit& cone) {
  math::SwingTwist st = math::swing_twist(quat_from_values(values), cone.twist_axis);
  if (st.swing.w() < 0) st.swing.coeffs() = -st.swing.coeffs();
  return {st.swing, 2.0 * std::atan2(st.swing.vec().norm(), st.swing.w()),
          math::twist_angle(st.twist, cone.twist_axis)};
}

}  // namespace

std::vector<double> rest_pose(const Skeleton& skeleton) {
  std::vector<double> q(skeleton.position_count(), 0.0);
  const auto& L = skeleton.layout();
  for (std::size_t k = 0; k < skeleton.joint_count(); ++k) {
    const auto at =
        static_cast<std::size_t>(skeleton.position_begin(JointId{static_cast<std::int32_t>(k)}));
    if (L.kind[k] == kBall) q[at] = 1.0;
    if (L.kind[k] == kFree) q[at + 3] = 1.0;
  }
  return q;
}

math::RigidTransform local_transform(const Skeleton& skeleton, JointId j,
                                     std::span<const double> values) {
  KINEMA_ASSERT(values.size() == size_of(skeleton, j), "local_transform: wrong number of values");
  const auto& L = skeleton.layout();
  return local_of(L, j.index(), values.data());
}

void local_transforms(const Skeleton& skeleton, std::span<const double> q,
                      std::span<math::RigidTransform> local) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "local_transforms: q has the wrong size");
  KINEMA_ASSERT(local.size() == skeleton.joint_count(),
                "local_transforms: output has the wrong size");
  const auto& L = skeleton.layout();
  for (std::size_t k = 0; k < local.size(); ++k) {
    const auto at =
        static_cast<std::size_t>(skeleton.position_begin(JointId{static_cast<std::int32_t>(k)}));
    local[k] = local_of(L, k, q.data() + at);
  }
}

core::Result<void> joint_values_from_local_transform(const Skeleton& skeleton, JointId j,
                                                     const math::RigidTransform& local,
                                                     std::span<double> values,
                                                     std::span<const double> previous) {
  KINEMA_ASSERT(values.size() == size_of(skeleton, j),
                "joint_values_from_local_transform: values has the wrong size");
  KINEMA_ASSERT(previous.empty() || previous.size() == values.size(),
                "joint_values_from_local_transform: previous has the wrong size");
  const auto& L = skeleton.layout();
  const auto k = static_cast<std::size_t>(j.index());
  const math::RigidTransform a = articulation_of(L, k, local);
  double* v = values.data();
  switch (L.kind[k]) {
    case kRevolute:
      v[0] = math::twist_angle(a.rotation, L.axis[k]);
      break;
    case kPrismatic:
      v[0] = a.translation.dot(L.axis[k]);
      break;
    case kBall:
      write_quat(a.rotation, v);
      break;
    case kFree:
      v[0] = a.translation.x();
      v[1] = a.translation.y();
      v[2] = a.translation.z();
      write_quat(a.rotation, v + 3);
      break;
    case kChannels: {
      const auto begin = static_cast<std::size_t>(L.channel_begin[k]);
      const auto end = static_cast<std::size_t>(L.channel_begin[k + 1]);
      int rotations = 0;
      for (std::size_t c = begin; c < end; ++c) {
        const Channel& ch = L.channels[c];
        if (ch.kind == ChannelKind::kTranslation) {
          v[c - begin] = a.translation.dot(ch.axis);
        } else {
          ++rotations;
        }
      }
      if (rotations == 0) break;
      if (rotations == 1) {
        for (std::size_t c = begin; c < end; ++c) {
          if (L.channels[c].kind == ChannelKind::kRotation)
            v[c - begin] = math::twist_angle(a.rotation, L.channels[c].axis);
        }
        break;
      }
      const auto triple = euler_triple(L, k);
      if (!triple) {
        return core::make_error(
            core::ErrorCode::kUnsupported,
            fmt::format("joint '{}' has rotation channels that are not an Euler triple about "
                        "coordinate axes; its values cannot be recovered from a rotation",
                        skeleton.name(j)));
      }
      math::EulerAngles e;
      if (previous.empty()) {
        e = math::euler_from_quat(a.rotation, triple->convention);
      } else {
        math::Vec3 before;
        for (std::size_t i = 0; i < 3; ++i)
          before[static_cast<Eigen::Index>(i)] = triple->sign[i] * previous[triple->channel[i]];
        e = math::euler_from_quat_continuous(a.rotation, triple->convention, before);
      }
      for (std::size_t i = 0; i < 3; ++i)
        v[triple->channel[i]] = triple->sign[i] * e.angles[static_cast<Eigen::Index>(i)];
      break;
    }
    default:
      break;
  }
  return core::ok();
}

core::Result<void> pose_from_local_transforms(const Skeleton& skeleton,
                                              std::span<const math::RigidTransform> local,
                                              std::span<double> q,
                                              std::span<const double> previous) {
  KINEMA_ASSERT(local.size() == skeleton.joint_count(),
                "pose_from_local_transforms: local has the wrong size");
  KINEMA_ASSERT(q.size() == skeleton.position_count(),
                "pose_from_local_transforms: q has the wrong size");
  KINEMA_ASSERT(previous.empty() || previous.size() == q.size(),
                "pose_from_local_transforms: previous size");
  for (std::size_t k = 0; k < local.size(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(skeleton.position_begin(j));
    const std::size_t n = size_of(skeleton, j);
    auto done =
        joint_values_from_local_transform(skeleton, j, local[k], q.subspan(at, n),
                                          previous.empty() ? previous : previous.subspan(at, n));
    if (!done) return done;
  }
  return core::ok();
}

bool within_limits(const Skeleton& skeleton, std::span<const double> q, double tolerance) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "within_limits: q has the wrong size");
  const auto& L = skeleton.layout();
  const auto limits = skeleton.dof_limits();
  for (std::size_t k = 0; k < skeleton.joint_count(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(skeleton.position_begin(j));
    if (L.kind[k] == kBall) {
      const auto& cone = skeleton.joint(j).cone;
      if (!cone) continue;
      const ConeAngles a = cone_angles(q.data() + at, *cone);
      const double swing = a.swing_angle;
      const double twist = a.twist_angle;
      if (swing > cone->max_swing + tolerance || twist < cone->min_twist - tolerance ||
          twist > cone->max_twist + tolerance) {
        return false;
      }
      continue;
    }
    if (L.kind[k] == kFree) continue;
    const auto dof = static_cast<std::size_t>(skeleton.dof_begin(j));
    for (std::size_t d = 0; d < size_of(skeleton, j); ++d) {
      const double x = q[at + d];
      if (!(x >= limits[dof + d].lower - tolerance && x <= limits[dof + d].upper + tolerance))
        return false;
    }
  }
  return true;
}

bool clamp_to_limits(const Skeleton& skeleton, std::span<double> q) {
  KINEMA_ASSERT(q.size() == skeleton.position_count(), "clamp_to_limits: q has the wrong size");
  const auto& L = skeleton.layout();
  const auto limits = skeleton.dof_limits();
  bool changed = false;
  for (std::size_t k = 0; k < skeleton.joint_count(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(skeleton.position_begin(j));
    if (L.kind[k] == kBall) {
      const auto& cone = skeleton.joint(j).cone;
      if (!cone) continue;
      const ConeAngles a = cone_angles(q.data() + at, *cone);
      const double swing = a.swing_angle;
      const double twist = a.twist_angle;
      const double clamped_twist = std::clamp(twist, cone->min_twist, cone->max_twist);
      if (swing <= cone->max_swing && clamped_twist == twist) continue;
      math::Quat swing_q = a.swing;
      if (swing > cone->max_swing) {
        const math::Vec3 axis = a.swing.vec().normalized();
        swing_q = axis_rotation(axis, cone->max_swing);
      }
      write_quat((swing_q * axis_rotation(cone->twist_axis, clamped_twist)).normalized(),
                 q.data() + at);
      changed = true;
      continue;
    }
    if (L.kind[k] == kFree) continue;
    const auto dof = static_cast<std::size_t>(skeleton.dof_begin(j));
    for (std::size_t d = 0; d < size_of(skeleton, j); ++d) {
      double& x = q[at + d];
      const double c = std::isnan(x) ? std::clamp(0.0, limits[dof + d].lower, limits[dof + d].upper)
                                     : std::clamp(x, limits[dof + d].lower, limits[dof + d].upper);
      if (c != x || std::isnan(x)) {
        x = c;
        changed = true;
      }
    }
  }
  return changed;
}

void integrate(const Skeleton& skeleton, std::span<const double> q, std::span<const double> v,
               double dt, std::span<double> out) {
  KINEMA_ASSERT(q.size() == skeleton.position_count() && out.size() == q.size(),
                "integrate: q size");
  KINEMA_ASSERT(v.size() == skeleton.dof_count(), "integrate: v size");
  const auto& L = skeleton.layout();
  for (std::size_t k = 0; k < skeleton.joint_count(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(skeleton.position_begin(j));
    const auto dof = static_cast<std::size_t>(skeleton.dof_begin(j));
    if (L.kind[k] == kBall || L.kind[k] == kFree) {
      const std::size_t r = L.kind[k] == kBall ? 0 : 3;
      for (std::size_t i = 0; i < r; ++i) out[at + i] = q[at + i] + dt * v[dof + i];
      const math::Vec3 omega(v[dof + r], v[dof + r + 1], v[dof + r + 2]);
      write_quat(
          (quat_from_values(q.data() + at + r) * math::quat_from_rotvec(omega * dt)).normalized(),
          out.data() + at + r);
      continue;
    }
    for (std::size_t i = 0; i < size_of(skeleton, j); ++i)
      out[at + i] = q[at + i] + dt * v[dof + i];
  }
}

void interpolate_pose(const Skeleton& skeleton, std::span<const double> a,
                      std::span<const double> b, double t, std::span<double> out) {
  KINEMA_ASSERT(
      a.size() == skeleton.position_count() && b.size() == a.size() && out.size() == a.size(),
      "interpolate_pose: sizes");
  const auto& L = skeleton.layout();
  for (std::size_t k = 0; k < skeleton.joint_count(); ++k) {
    const JointId j{static_cast<std::int32_t>(k)};
    const auto at = static_cast<std::size_t>(skeleton.position_begin(j));
    const std::size_t n = size_of(skeleton, j);
    if (L.kind[k] == kBall || L.kind[k] == kFree) {
      const std::size_t r = L.kind[k] == kBall ? 0 : 3;
      const math::Quat qa = quat_from_values(a.data() + at + r);
      const math::Quat qb = quat_from_values(b.data() + at + r);
      for (std::size_t i = 0; i < r; ++i) out[at + i] = a[at + i] + t * (b[at + i] - a[at + i]);
      write_quat(math::slerp(qa, qb, t), out.data() + at + r);
      continue;
    }
    const auto triple = euler_triple(L, k);
    if (!triple) {
      for (std::size_t i = 0; i < n; ++i) out[at + i] = a[at + i] + t * (b[at + i] - a[at + i]);
      continue;
    }
    // Rotation part by slerp, read back as the angles nearest the linear blend; translations
    // linear.
    math::Quat qa = math::Quat::Identity();
    math::Quat qb = math::Quat::Identity();
    math::Vec3 blend;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::size_t c = at + static_cast<std::size_t>(triple->channel[i]);
      const math::Vec3 axis =
          L.channels[static_cast<std::size_t>(L.channel_begin[k]) + triple->channel[i]].axis;
      qa = qa * axis_rotation(axis, a[c]);
      qb = qb * axis_rotation(axis, b[c]);
      blend[static_cast<Eigen::Index>(i)] = triple->sign[i] * (a[c] + t * (b[c] - a[c]));
    }
    for (std::size_t i = 0; i < n; ++i) out[at + i] = a[at + i] + t * (b[at + i] - a[at + i]);
    const math::EulerAngles e =
        math::euler_from_quat_continuous(math::slerp(qa, qb, t), triple->convention, blend);
    for (std::size_t i = 0; i < 3; ++i) {
      out[at + static_cast<std::size_t>(triple->channel[i])] =
          triple->sign[i] * e.angles[static_cast<Eigen::Index>(i)];
    }
  }
}

}  // namespace kinema::skeleton
