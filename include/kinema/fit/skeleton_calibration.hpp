#pragma once
/// @file
/// Subject calibration of a kinema skeleton (BVH, glTF, URDF, the generic humanoid) from labelled
/// markers: the lengths of its bones and where its markers sit on them, estimated from the data —
/// a static trial or the first second of a take — never from a truth. The skeleton's structure
/// and joint axes stay; each bone's rest offset is scaled along itself.
///
/// The estimate is joint: per-frame poses, one scale per bone (left and right bones sharing one
/// when `symmetric`) and one offset per marker minimise the markers' squared residuals over the
/// frames used, with Gaussian priors that keep each bone's scale near the figure's common scale
/// (bones no marker sees follow the others) and each marker near its placement. Per-frame inverse
/// kinematics (ik::solve_ik) gives the starting poses; then one Levenberg–Marquardt solve over all
/// unknowns at once, the frames eliminated by their Schur complement (the normal equations are an
/// arrow: frames couple only through the bones and markers), as bundle adjustment does. Metres,
/// seconds; the world frame of the trajectories.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::fit {

/// Options of calibrate_skeleton. Lengths in metres.
struct SkeletonCalibrationOptions {
  /// Frames used, evenly spaced over the trajectories (all when fewer; ≥ 1).
  std::size_t max_frames = 40;
  /// Iterations of the joint Levenberg–Marquardt solve (≥ 1).
  int iterations = 30;
  /// Levenberg–Marquardt iterations of the per-frame IK that starts it (≥ 1).
  int ik_iterations = 40;
  /// Left and right bones (names mirrored: Left/Right, L/R before a capital, _l/_r, .L/.R) share
  /// one scale.
  bool symmetric = true;
  /// The markers' noise: the residuals' standard deviation (> 0).
  double marker_noise_m = 0.005;
  /// Standard deviation of a bone's scale around the figure's common scale (> 0; unitless).
  double bone_scale_sd = 0.15;
  /// Standard deviation of a marker's offset around its placement; 0 keeps the offsets fixed.
  double marker_offset_sd_m = 0.01;
  /// Standard deviation of each non-root rotation channel around its rest value (radians; 0, the
  /// default, is off): a prior that holds what the markers do not see (girdle joints such as CMU's
  /// LHipJoint, fingers, the neck chain) at rest — and biases what they do see when the motion
  /// is far from the rest pose (docs/fit.md).
  double pose_prior_sd_rad = 0.0;
  /// Joints whose DOFs stay at their rest values in every frame: parts of one rigid segment that
  /// the skeleton splits (CMU's LHipJoint and RHipJoint inside the pelvis: free, they let the hip
  /// centres wander against the pelvis markers). `pelvis_internal_joints` lists them for a
  /// humanoid.
  std::vector<std::string> locked_joints{};
  /// Frames seeing fewer matched markers are skipped (≥ 3).
  std::size_t min_markers = 6;

  /// kInvalidArgument naming the field when a value is out of its range.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The calibrated subject.
struct SkeletonCalibration {
  skeleton::Skeleton skeleton;                    ///< Bones scaled.
  std::vector<skeleton::PlacedMarker> markers{};  ///< Offsets estimated (same order as given).
  /// Per joint of the skeleton, the scale of its rest offset (1 where it has none).
  std::vector<double> bone_scales{};
  double common_scale = 1.0;  ///< The figure's overall scale (the mean the priors pull toward).
  std::vector<std::size_t> frames{};         ///< The trajectory frames used.
  std::vector<std::vector<double>> poses{};  ///< The fitted pose of each frame used.
  double rms_m = 0.0;  ///< Marker residual RMS over the frames used, at the end (metres).
  std::size_t matched_markers = 0;  ///< Placed markers that a trajectory column names.
};

/// Calibrates `skeleton` (lengths in metres; its rest pose a standing figure, as place_markers
/// needs) carrying `markers` (placed on it, names matched to the trajectory columns by
/// match_markers) to the labelled `trajectories`. The first frame used starts from the rest pose
/// moved onto the markers (Kabsch of the placed markers); each next frame from the previous one.
/// Fails with kInvalidArgument when the options or trajectories do not validate, fewer than six
/// placed markers are named by the data, a marker rides a joint the skeleton lacks, or no frame
/// sees min_markers of them, a locked joint is not in the skeleton; kNumerical when the root cannot
/// be placed on the first frame.
[[nodiscard]] core::Result<SkeletonCalibration> calibrate_skeleton(
    const skeleton::Skeleton& skeleton, std::span<const skeleton::PlacedMarker> markers,
    const mocap::MarkerTrajectories& trajectories, const SkeletonCalibrationOptions& options = {});

/// The joints strictly between a humanoid's pelvis and its hips (CMU's LHipJoint and RHipJoint):
/// parts of the rigid pelvis that the skeleton articulates, to lock in a calibration. Empty when
/// the map lacks the pelvis or a hip, or nothing lies between.
[[nodiscard]] std::vector<std::string> pelvis_internal_joints(const skeleton::Skeleton& skeleton,
                                                              const skeleton::HumanoidMap& roles);

/// The name of the mirrored joint ("LeftUpLeg" → "RightUpLeg", "LHipJoint" → "RHipJoint",
/// "femur_l" → "femur_r", "thigh.L" → "thigh.R"), or empty when the name has no side.
[[nodiscard]] std::string mirrored_name(const std::string& name);

}  // namespace kinema::fit
