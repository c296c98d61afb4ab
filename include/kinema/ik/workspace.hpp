#pragma once
/// @file
/// Workspaces of a chain: the reachable workspace (every point the effector reaches in some
/// orientation) by sampling poses uniformly within the limits, and the dextrous workspace (the
/// points reachable in every one of a set of orientations) by six-dimensional IK at the centres of
/// the reachable voxels. Volumes are voxel counts × voxel size³: the reachable estimate converges
/// from below as the samples grow (holes fill) and overshoots at the surface by about half a voxel.
#include <cstdint>
#include <span>
#include <vector>

#include "kinema/math/types.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::ik {

struct WorkspaceOptions {
  int samples = 20000;  ///< Random poses for the reachable workspace (≥ 1).
  std::uint64_t seed = 1;
  /// Edge of a voxel (skeleton units); 0 picks one so that the sampled bounding box holds about
  /// samples / 8 voxels.
  double voxel_size = 0.0;
  /// Orientations (world_from_effector) the dextrous workspace must reach; empty: the six that
  /// point the effector's z axis along ±x, ±y, ±z. No dextrous workspace when `dextrous` is false.
  std::vector<math::Quat> orientations{};
  bool dextrous = true;
  /// Iteration budget of each dextrous IK check (Levenberg–Marquardt with restarts).
  int dextrous_iterations = 200;
  /// Position and orientation tolerance of a dextrous check: a quarter voxel and 1e-3 rad.
  double orientation_tolerance_rad = 1e-3;
};

struct Workspace {
  std::vector<math::Vec3> samples;           ///< Effector positions of the random poses (world).
  std::vector<math::Vec3> reachable_voxels;  ///< Centres of voxels holding a sample.
  std::vector<math::Vec3> dextrous_voxels;   ///< Centres reached in every orientation.
  double voxel_size = 0.0;
  double reachable_volume = 0.0;          ///< Units³.
  double dextrous_volume = 0.0;           ///< Units³.
  math::Vec3 lower = math::Vec3::Zero();  ///< Bounding box of the samples.
  math::Vec3 upper = math::Vec3::Zero();
  double max_reach = 0.0;  ///< Largest distance of a sample from the root joint's origin.
  int orientations = 0;    ///< Size of the dextrous orientation set used.
};

/// Samples the workspace of the chain from `root` (its DOFs included) to `effector`'s point
/// `point_in_effector`; every other DOF stays at `q` (position_count() values). Unlimited
/// rotational DOFs are sampled within ±π of their value in q (a full turn), unlimited
/// translations are held. Preconditions
/// (KINEMA_ASSERT): root an ancestor of effector, q sized, samples ≥ 1. Cost: samples forward
/// kinematics plus, for the dextrous part, up to voxels × orientations IK solves.
[[nodiscard]] Workspace sample_workspace(const skeleton::Skeleton& skeleton,
                                         std::span<const double> q, skeleton::JointId root,
                                         skeleton::JointId effector,
                                         const math::Vec3& point_in_effector = math::Vec3::Zero(),
                                         const WorkspaceOptions& options = {});

}  // namespace kinema::ik
