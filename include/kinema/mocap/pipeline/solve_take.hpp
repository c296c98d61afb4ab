#pragma once
/// @file
/// The capture's last step on labelled markers: the subject calibrated from the take's first
/// second (fit::calibrate_skeleton: bone lengths and marker offsets from the data), then every
/// frame solved by marker inverse kinematics with the feet kept on the floor (fit::solve_marker_ik
/// on the skeleton written as a model, skeleton/osim_from_skeleton.hpp) — markers in, a moving
/// skeleton out. And the fitted skeleton judged against a simulated take's true joint centres.
/// World frame Z up (the studio's), metres, seconds, radians.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/fit/marker_ik.hpp"
#include "kinema/fit/skeleton_calibration.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/pipeline/evaluate.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::mocap {

/// How solve_markers fits.
struct SolveOptions {
  /// The first this many seconds calibrate the subject (> 0; the whole take when shorter).
  double calibration_seconds = 1.0;
  fit::SkeletonCalibrationOptions calibration{};
  /// The floor: kAuto puts it at the lowest foot marker of the calibration seconds (less the
  /// marker's radius), kHeight at `floor_height_m`, kNone leaves the feet free.
  enum class Floor : std::uint8_t { kAuto, kHeight, kNone };
  Floor floor = Floor::kAuto;
  double floor_height_m = 0.0;  ///< World z of the floor plane for kHeight.
  /// Weight of a coordinate task pulling every non-root rotation toward the rest pose (per
  /// radian², against the markers' per metre²; ≥ 0, 0: off): it decides what the markers leave
  /// free (a middle spine joint, the neck chain, fingers) and barely moves the rest.
  double rest_weight = 1e-5;
  /// Marker samples further than this from the first solve's marker are dropped and the take
  /// solved again (a mislabelled marker or a named ghost; metres, ≥ 0, 0: off).
  double outlier_m = 0.03;
  /// Levenberg–Marquardt iterations per frame of the marker IK (> 0).
  int ik_iterations = 100;

  /// kInvalidArgument naming the field when a value is out of range.
  [[nodiscard]] core::Result<void> validate() const;
};

/// A fitted take.
struct SolvedMotion {
  skeleton::Motion motion;                        ///< The calibrated figure, one pose per frame.
  std::vector<skeleton::PlacedMarker> markers{};  ///< The calibrated markers on it.
  fit::SkeletonCalibration calibration;
  std::optional<fit::FloorPlane> floor{};  ///< The floor the feet were kept on (contacts: markers).
  double floor_height_m = 0.0;             ///< The floor plane's z (the contacts keep a radius).
  std::vector<std::string> contact_markers{};  ///< The foot markers kept above the floor.
  std::vector<fit::MarkerIkFrame> frames{};    ///< Per frame, the IK's report.
  double marker_rms_m = 0.0;                   ///< Over every frame and seen marker.
  std::size_t restarts = 0;
  std::size_t outliers = 0;  ///< Marker samples dropped as outliers (SolveOptions::outlier_m).
  double seconds = 0.0;      ///< Wall time.
};

/// Fits `figure` (lengths in metres, standing at rest; its proportions only a start: the bones
/// come from the data) carrying `set` to the named markers `markers` (the set's names; others are
/// ignored): places the set on the figure, calibrates the subject on the first
/// calibration_seconds, then solves every frame, warm-started, the contact markers (those riding
/// the ankle and toe roles) on or above the floor. Fails with kInvalidArgument for bad options or
/// trajectories, a figure the humanoid roles do not map or the set does not place on, and as the
/// calibration and the IK do.
[[nodiscard]] core::Result<SolvedMotion> solve_markers(const MarkerTrajectories& markers,
                                                       const skeleton::Skeleton& figure,
                                                       const skeleton::MarkerSet& set,
                                                       const SolveOptions& options = {});

/// The fitted skeleton against true joint centres (a simulated take's joints.json: columns named
/// by the filmed figure's joints), over its humanoid role joints (pelvis, hips, knees, ankles,
/// toes, spine, chest, neck, head, clavicles, shoulders, elbows, wrists, fingers: what a marker
/// set determines) that the truth names: MPJPE; the angle between each fitted role bone (from the
/// nearest compared ancestor) and the true one, per frame — the truth has positions only, so this
/// is the joint angle error as bone directions; each role bone's length against the true joint
/// centres' median distance; and how far the contact markers went below the floor. Absent
/// (nullopt) when the roles do not map, fewer than three joints match or the frame counts differ.
[[nodiscard]] std::optional<SkeletonEvaluation> evaluate_skeleton(
    const SolvedMotion& solved, const MarkerTrajectories& true_joints);

}  // namespace kinema::mocap
