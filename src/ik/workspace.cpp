#include "kinema/ik/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "random_pose.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/ik/solve.hpp"
#include "kinema/math/random_rotation.hpp"
#include "kinema/skeleton/forward_kinematics.hpp"
#include "kinema/skeleton/pose.hpp"

namespace kinema::ik {
namespace {

using math::Quat;
using math::Vec3;
using skeleton::JointId;

std::vector<Quat> default_orientations() {
  const double h = math::kPi / 2;
  return {Quat::Identity(),
          Quat(Eigen::AngleAxisd(h, Vec3::UnitX())),
          Quat(Eigen::AngleAxisd(-h, Vec3::UnitX())),
          Quat(Eigen::AngleAxisd(h, Vec3::UnitY())),
          Quat(Eigen::AngleAxisd(-h, Vec3::UnitY())),
          Quat(Eigen::AngleAxisd(math::kPi, Vec3::UnitX()))};
}

}  // namespace

Workspace sample_workspace(const skeleton::Skeleton& s, std::span<const double> q, JointId root,
                           JointId effector, const Vec3& point_in_effector,
                           const WorkspaceOptions& options) {
  KINEMA_ASSERT(q.size() == s.position_count(), "sample_workspace: q has the wrong size");
  KINEMA_ASSERT(root.valid() && effector.valid() && root.index() < s.joint_count() &&
                    effector.index() < s.joint_count() && s.is_ancestor(root, effector),
                "sample_workspace: root must be an ancestor of the effector");
  KINEMA_ASSERT(options.samples >= 1, "sample_workspace: samples must be at least 1");
  Workspace out;
  std::vector<int> dofs;
  for (JointId j = effector; j.valid(); j = s.parent(j)) {
    for (int d = 0; d < s.dof_count(j); ++d) dofs.push_back(s.dof_begin(j) + d);
    if (j == root) break;
  }
  math::SplitMix64 rng(options.seed);
  std::vector<double> pose(q.begin(), q.end());
  std::vector<math::RigidTransform> world(s.joint_count());
  std::vector<double> lower(s.dof_count()), upper(s.dof_count());
  for (std::size_t d = 0; d < s.dof_count(); ++d) {
    lower[d] = s.dof_limits()[d].lower;
    upper[d] = s.dof_limits()[d].upper;
  }
  skeleton::forward_kinematics(s, pose, world);
  const Vec3 origin = world[root.index()].translation;
  out.samples.reserve(static_cast<std::size_t>(options.samples));
  for (int k = 0; k < options.samples; ++k) {
    std::copy(q.begin(), q.end(), pose.begin());
    detail::randomise_dofs(s, dofs, lower, upper, rng, pose);
    skeleton::clamp_to_limits(s, pose);
    skeleton::forward_kinematics(s, pose, world);
    const Vec3 p = world[effector.index()].apply(point_in_effector);
    out.samples.push_back(p);
    out.max_reach = std::max(out.max_reach, (p - origin).norm());
  }
  out.lower = out.upper = out.samples.front();
  for (const Vec3& p : out.samples) {
    out.lower = out.lower.cwiseMin(p);
    out.upper = out.upper.cwiseMax(p);
  }
  const Vec3 extent =
      (out.upper - out.lower).cwiseMax(Vec3::Constant(1e-9 * (1.0 + out.max_reach)));
  double h = options.voxel_size;
  if (!(h > 0.0)) {
    // A flat or thin workspace: size voxels from the dimensions it has.
    double volume = 1.0;
    int dimensions = 0;
    for (int i = 0; i < 3; ++i) {
      if (extent[i] > 1e-6 * extent.maxCoeff()) {
        volume *= extent[i];
        ++dimensions;
      }
    }
    h = std::pow(volume / std::max(1.0, options.samples / 8.0), 1.0 / std::max(dimensions, 1));
  }
  out.voxel_size = h;
  // Voxel keys: integer coordinates packed into 64 bits.
  auto key_of = [&](const Vec3& p) {
    const Eigen::Vector3i c = ((p - out.lower) / h).array().floor().cast<int>();
    return (static_cast<std::uint64_t>(c.x() & 0x1FFFFF) << 42) |
           (static_cast<std::uint64_t>(c.y() & 0x1FFFFF) << 21) |
           static_cast<std::uint64_t>(c.z() & 0x1FFFFF);
  };
  std::unordered_set<std::uint64_t> seen;
  for (const Vec3& p : out.samples) {
    if (seen.insert(key_of(p)).second) {
      const Vec3 cell = ((p - out.lower) / h).array().floor();
      out.reachable_voxels.push_back(out.lower + (cell + Vec3::Constant(0.5)) * h);
    }
  }
  const double cell_volume = h * h * h;
  out.reachable_volume = static_cast<double>(out.reachable_voxels.size()) * cell_volume;
  if (!options.dextrous) return out;
  const std::vector<Quat> orientations =
      options.orientations.empty() ? default_orientations() : options.orientations;
  out.orientations = static_cast<int>(orientations.size());
  IkScratch scratch = make_ik_scratch(s);
  std::vector<double> guess(q.begin(), q.end());
  for (const Vec3& centre : out.reachable_voxels) {
    bool every = true;
    for (const Quat& orientation : orientations) {
      const IkTarget target{.effector = effector,
                            .point_in_effector = point_in_effector,
                            .position = centre,
                            .orientation = orientation.normalized()};
      std::copy(q.begin(), q.end(), guess.begin());
      const IkResult result =
          solve_ik(s, std::span(&target, 1), guess,
                   {.root = root,
                    .position_tolerance_m = 0.25 * h,
                    .orientation_tolerance_rad = options.orientation_tolerance_rad,
                    .max_iterations = options.dextrous_iterations,
                    .seed = options.seed},
                   scratch);
      if (result.status != IkStatus::kConverged) {
        every = false;
        break;
      }
    }
    if (every) out.dextrous_voxels.push_back(centre);
  }
  out.dextrous_volume = static_cast<double>(out.dextrous_voxels.size()) * cell_volume;
  return out;
}

}  // namespace kinema::ik
