#include "random_pose.hpp"

#include <algorithm>
#include <cmath>
#include <variant>

namespace kinema::ik::detail {

bool is_rotational_dof(const skeleton::Skeleton& s, int dof) {
  const skeleton::JointId j = s.joint_of_dof(dof);
  const auto& articulation = s.joint(j).articulation;
  if (std::holds_alternative<skeleton::PrismaticJoint>(articulation)) return false;
  if (const auto* channels = std::get_if<skeleton::ChannelJoint>(&articulation)) {
    return channels->channels[static_cast<std::size_t>(dof - s.dof_begin(j))].kind ==
           skeleton::ChannelKind::kRotation;
  }
  if (std::holds_alternative<skeleton::FreeJoint>(articulation)) return dof - s.dof_begin(j) >= 3;
  return true;
}

void randomise_dofs(const skeleton::Skeleton& s, std::span<const int> dofs,
                    std::span<const double> lower, std::span<const double> upper,
                    math::SplitMix64& rng, std::span<double> q) {
  for (const int dof : dofs) {
    const skeleton::JointId j = s.joint_of_dof(dof);
    const auto& articulation = s.joint(j).articulation;
    if (std::holds_alternative<skeleton::BallJoint>(articulation)) {
      if (dof == s.dof_begin(j)) {
        const math::Quat r = math::random_rotation(rng);
        double* v = q.data() + s.position_begin(j);
        v[0] = r.w();
        v[1] = r.x();
        v[2] = r.y();
        v[3] = r.z();
      }
      continue;
    }
    if (std::holds_alternative<skeleton::FreeJoint>(articulation)) continue;
    const auto d = static_cast<std::size_t>(dof);
    auto& v = q[static_cast<std::size_t>(s.position_begin(j) + dof - s.dof_begin(j))];
    if (std::isfinite(lower[d]) && std::isfinite(upper[d])) {
      v = rng.uniform(lower[d], upper[d]);
    } else if (is_rotational_dof(s, dof)) {
      v = std::clamp(v + rng.uniform(-math::kPi, math::kPi), lower[d], upper[d]);
    }
  }
}

}  // namespace kinema::ik::detail
