#pragma once
/// @file
/// Functional joint centres and axes: where two segments' marker clusters say their joint is,
/// from how the segments move relative to each other, not from where markers sit on the skin.
/// SCoRE (the symmetrical centre of rotation estimation, Ehrig et al. 2006, J. Biomech. 39:2798)
/// finds the point fixed in both segments; SARA (the symmetrical axis of rotation approach, Ehrig
/// et al. 2007, J. Biomech. 40:2150) the axis fixed in both. Both are linear least squares over
/// the frames where both segments are seen, and both move (neither needs a still segment).
/// World frame, metres, radians.
#include <cstddef>
#include <span>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/rigid_transform.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"

namespace kinema::fit {

/// A segment's pose per frame, from a cluster of its markers.
struct SegmentPoses {
  /// The segment frame: origin at the cluster's centroid and axes along the world's at the
  /// reference frame (the first frame where every marker of the cluster is seen).
  std::vector<math::Vec3> reference{};  ///< Each cluster marker in the segment frame (metres).
  std::size_t reference_frame = 0;
  /// Per frame, world_from_segment; `valid` false where fewer than min_markers were seen.
  std::vector<math::RigidTransform> world_from_segment{};
  std::vector<bool> valid{};
  /// RMS of the cluster fits over the valid frames (metres): how rigid the cluster is.
  double rms_m = 0.0;
};

/// Options of segment_poses.
struct SegmentPoseOptions {
  std::size_t min_markers = 3;  ///< Markers seen in a frame for its pose (≥ 3).
  /// A frame whose cluster fit has an RMS above this is left invalid (a marker swapped or
  /// jumping; metres, > 0).
  double max_rms_m = 0.01;
};

/// The pose of the segment carried by the markers in `columns` (indices into
/// trajectories.markers) in every frame: the least-squares rigid motion (Kabsch) of the reference
/// shape onto the seen markers. Fails with kInvalidArgument when the trajectories do not
/// validate, fewer than three columns are given or one is out of range or repeated, the options
/// are out of range, or no frame sees every marker of the cluster (no reference shape).
[[nodiscard]] core::Result<SegmentPoses> segment_poses(
    const mocap::MarkerTrajectories& trajectories, std::span<const std::size_t> columns,
    const SegmentPoseOptions& options = {});

/// Options of the functional fits.
struct FunctionalJointOptions {
  std::size_t min_frames = 10;  ///< Frames where both segments are valid (≥ 3).
  /// A direction the relative motion did not explore makes the fit undetermined along it: a
  /// singular value below this fraction of the largest is dropped (minimum-norm solution).
  double rank_tolerance = 1e-6;
  /// The centre counts as determined when the smallest singular value is at least this fraction
  /// of the largest (a hinge or a short range of motion gives less; in (0, 1)).
  double min_conditioning = 0.1;
};

/// A joint centre fixed in both segments.
struct FunctionalJointCentre {
  math::Vec3 in_parent = math::Vec3::Zero();  ///< In the parent segment's frame (metres).
  math::Vec3 in_child = math::Vec3::Zero();   ///< In the child segment's frame (metres).
  /// RMS over the frames of the distance between the centre as each segment carries it: how well
  /// one point stays fixed in both (metres).
  double rms_m = 0.0;
  std::size_t frames = 0;
  /// The smallest singular value of the stacked system over the largest (0 … 1).
  double conditioning = 0.0;
  /// conditioning ≥ min_conditioning. False when the motion left the centre (nearly)
  /// undetermined along some direction (a hinge: the centre is anywhere on its axis; the
  /// minimum-norm point, nearest the clusters' centroids, is returned — use sara_joint_axis then).
  bool determined = true;
};

/// SCoRE: the point c with R_p c_p + t_p = R_c c_c + t_c in every frame where both are valid, in
/// the least-squares sense (6 unknowns). Fails with kInvalidArgument when the two have different
/// frame counts or fewer than min_frames common valid frames, kNumerical when nothing moved
/// (every singular value below the tolerance).
[[nodiscard]] core::Result<FunctionalJointCentre> score_joint_centre(
    const SegmentPoses& parent, const SegmentPoses& child,
    const FunctionalJointOptions& options = {});

/// A joint axis fixed in both segments (a hinge: knee, elbow, ankle).
struct FunctionalJointAxis {
  math::Vec3 in_parent = math::Vec3::UnitX();  ///< Unit, in the parent segment's frame.
  math::Vec3 in_child = math::Vec3::UnitX();   ///< Unit, in the child segment's frame.
  /// A point on the axis in each frame (SCoRE's minimum-norm solution; metres).
  math::Vec3 point_in_parent = math::Vec3::Zero();
  math::Vec3 point_in_child = math::Vec3::Zero();
  /// RMS angle between the axis as each segment carries it over the frames (radians).
  double rms_rad = 0.0;
  /// The smallest singular value over the second smallest: near 0 for a clean hinge, near 1 when
  /// the joint turned about more than one axis (the axis is then not meaningful).
  double hinge_ratio = 0.0;
  std::size_t frames = 0;
};

/// SARA: the unit axis with R_p a_p = R_c a_c in every common valid frame (least squares: the
/// right singular vector of the smallest singular value of the stacked [R_p, −R_c]), signed so
/// that it points along the parent frame's dominant component. Fails as score_joint_centre.
[[nodiscard]] core::Result<FunctionalJointAxis> sara_joint_axis(
    const SegmentPoses& parent, const SegmentPoses& child,
    const FunctionalJointOptions& options = {});

}  // namespace kinema::fit
