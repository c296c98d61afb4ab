#include "pose_edit.hpp"

#include <algorithm>
#include <array>
#include <vector>

#include "kinema/skeleton/pose.hpp"

namespace kinema::ik::detail {

core::Result<void> rotate_joint_in_world(const skeleton::Skeleton& skeleton, std::span<double> q,
                                         std::span<const math::RigidTransform> world,
                                         skeleton::JointId j, const math::Quat& correction) {
  const auto k = static_cast<std::size_t>(j.index());
  const auto begin = static_cast<std::size_t>(skeleton.position_begin(j));
  const auto count = static_cast<std::size_t>(skeleton.position_count(j));
  const std::span<double> values = q.subspan(begin, count);
  math::RigidTransform local = skeleton::local_transform(skeleton, j, values);
  const skeleton::JointId parent = skeleton.parent(j);
  const math::Quat parent_rotation = parent.valid()
                                         ? world[static_cast<std::size_t>(parent.index())].rotation
                                         : math::Quat::Identity();
  local.rotation = (parent_rotation.conjugate() * correction * world[k].rotation).normalized();
  // The previous values keep Euler triples continuous; a stack copy for the usual ≤ 16 values.
  std::array<double, 16> small{};
  std::vector<double> large;
  std::span<const double> previous;
  if (count <= small.size()) {
    std::copy(values.begin(), values.end(), small.begin());
    previous = std::span<const double>(small.data(), count);
  } else {
    large.assign(values.begin(), values.end());
    previous = large;
  }
  return skeleton::joint_values_from_local_transform(skeleton, j, local, values, previous);
}

}  // namespace kinema::ik::detail
