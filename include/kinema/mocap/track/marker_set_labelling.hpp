#pragma once
/// @file
/// Labelling without a template: which unlabelled point of a frame is which marker of a marker
/// set (skeleton/marker_set.hpp: the built-in sets, Plug-in-Gait names, a lab's own set), found
/// by fitting the set's body model to the frame. The result is a LabelTemplate
/// (label_template.hpp) that tracking then carries along the take.
///
/// The body model is a skeleton with the set placed on it: the generic humanoid
/// (skeleton/generic_humanoid.hpp), scaled to the points, or the caller's skeleton. Fitting a
/// frame:
/// 1. initial alignment: the model's height from the cloud's extent along `up` (tried at ±10 %);
///    the heading by search (rigid trimmed ICP of the standing model, arms out and down, from
///    `heading_steps` headings, plus the direction of motion when the caller knows it);
/// 2. from the best headings, each with the arms out and down and the legs together and in a
///    stride either way (walking frames otherwise fall into a mirrored fit), alternate a global
///    assignment of markers to points (Hungarian, Kuhn 1955 / Munkres 1957, with an outlier cost:
///    a marker may stay unassigned — missing — and a point may stay unassigned — a ghost) and a
///    pose fit (Levenberg–Marquardt over the root, every joint's rotation and, for the generic
///    body, its scale, with skeleton/jacobian.hpp's Jacobians and a prior toward the standing pose
///    of `pose_prior_m_per_rad`), the gate shrinking from `initial_gate_m` to `max_distance_m`;
/// 3. the fit with the lowest cost wins, then is restarted with the head turned ±35° and ±70°
///    about the body's up (a subject looking far to one side otherwise gets its four head markers
///    named after their neighbours). Left and right come from the body model itself: its
///    left markers ride its left limbs, so a mirrored fit costs more (front and back markers
///    disagree) and loses.
/// Cost: 15–65 ms of CPU per frame for 16–44 markers on a 2-core VM (it allocates; it is meant for
/// the frames that seed a take's labels, not for every frame). Accuracy: docs/mocap.md (far from
/// per-frame perfect; the frame label_take returns is right on 4 of 9 test takes).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/track/label_template.hpp"
#include "kinema/skeleton/humanoid.hpp"
#include "kinema/skeleton/marker_set.hpp"
#include "kinema/skeleton/skeleton.hpp"

namespace kinema::mocap {

/// The bone a marker is placed part of the way along (MarkerDef::toward): where along it a lab
/// puts the marker varies (a thigh marker at the middle or the lower third), so the fit weighs
/// the along-bone part of that marker's distance by a quarter. Invalid ids: a fixed marker.
struct MarkerSlide {
  skeleton::JointId from{};
  skeleton::JointId to{};
};

/// A marker set placed on a body: what label_frame fits. Build it once per set and subject.
struct MarkerSetModel {
  skeleton::Skeleton skeleton;
  skeleton::HumanoidMap roles{};
  std::vector<double> standing_pose{};  ///< Where the set was placed (position_count() values).
  skeleton::PlacedMarkerSet markers{};  ///< The set's markers, in the set's order.
  std::vector<MarkerSlide> slides{};    ///< Per marker (or empty: none slides).
  /// The fit may scale the body (uniformly, about its root): true for the generic humanoid,
  /// false for a caller's skeleton (its lengths are the subject's) and a calibrated model.
  bool scalable = true;
  /// The body's scale: where the search starts when scalable (then ±10 % and the points'
  /// extent decide), else the scale the fit keeps.
  double scale = 1.0;
};

/// The set on the generic humanoid of height `height_m` (the fit rescales it to the points).
/// Fails as skeleton::generic_humanoid and skeleton::place_markers do (a set riding a joint name
/// the generic body lacks is refused, naming the marker).
[[nodiscard]] core::Result<MarkerSetModel> make_marker_set_model(const skeleton::MarkerSet& set,
                                                                 double height_m = 1.75);

/// The set on the caller's skeleton (lengths in metres, the subject's own: the fit does not scale
/// it), roles `roles`, placed at `pose` (a standing pose). Fails as skeleton::place_markers does.
/// Precondition: pose has skeleton.position_count() values.
[[nodiscard]] core::Result<MarkerSetModel> make_marker_set_model(const skeleton::MarkerSet& set,
                                                                 const skeleton::Skeleton& skeleton,
                                                                 const skeleton::HumanoidMap& roles,
                                                                 std::span<const double> pose);

/// How a frame is fitted.
struct MarkerSetLabellingOptions {
  math::Vec3 up = math::Vec3::UnitZ();  ///< The points' up direction (unit vector).
  int heading_steps = 24;               ///< Headings tried, evenly over 360°.
  int refined_headings = 3;             ///< How many of the best headings get the full fit.
  /// A heading the subject is known to face (e.g. its direction of motion; world frame, any
  /// length, projected on the ground): always among the fully fitted ones.
  std::optional<math::Vec3> facing{};
  double initial_gate_m = 0.3;  ///< Assignment gate of the first alternation (metres).
  /// Final gate: a marker farther than this from every point of the fitted model stays
  /// unassigned (missing) and a point farther than this from every marker is a ghost (metres).
  double max_distance_m = 0.12;
  int alternations = 12;              ///< Assignment / pose-fit rounds per starting pose.
  int pose_iterations = 5;            ///< Levenberg–Marquardt steps per round.
  double pose_prior_m_per_rad = 0.1;  ///< Weight of the prior toward the standing pose.

  /// kInvalidArgument naming the field when `up` is not a unit vector, a count is below 1, a gate
  /// is not positive and finite, max_distance_m > initial_gate_m or the prior is negative.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The labels of one frame.
struct FrameLabelling {
  /// The set's marker names in the set's order; the position of the point assigned to each (world
  /// frame, metres), NaN where no point was (a missing marker).
  LabelTemplate labels{};
  /// Per input point: the index of its marker in the set, or −1 (a ghost, or a marker the set
  /// does not name).
  std::vector<int> marker_of_point{};
  /// Per marker of the set: the index of its point, or −1 (missing).
  std::vector<int> point_of_marker{};
  std::size_t assigned = 0;    ///< Markers with a point.
  double rms_m = 0.0;          ///< RMS distance, assigned points to the fitted model's markers.
  double scale = 1.0;          ///< Uniform scale the fit applied to the model (about its root).
  std::vector<double> pose{};  ///< The fitted pose vector (the model's skeleton).
  /// The fitted model's joints in the world (forward kinematics of the fitted pose, scaled).
  std::vector<math::Vec3> joints_in_world{};
  /// The fitted model's markers in the world, one per marker of the set (where the body model
  /// puts them, assigned or not).
  std::vector<math::Vec3> model_markers_in_world{};
  double cost = 0.0;  ///< The fit's objective: Σ min(d², gate²) plus the gate² per missing marker.
};

/// Labels the unlabelled `points` of one frame (world frame, metres; non-finite points are
/// ignored and stay −1) with `model`'s markers. Never fails on the data: a frame with too few
/// points gives an answer with few or no markers assigned (`assigned` says how many); fails
/// with kInvalidArgument only for invalid options.
[[nodiscard]] core::Result<FrameLabelling> label_frame(
    const MarkerSetModel& model, std::span<const math::Vec3> points,
    const MarkerSetLabellingOptions& options = {});

/// The model with each marker's offset taken from a labelled frame (the subject's own marker
/// placement: a "subject calibration"): every assigned marker of `labelling` (a label_frame result
/// of this model) moves to where its point was, in its joint's frame at the fitted pose; missing
/// markers keep the model's offset; the scale becomes the fitted one and stays fixed. Returns the
/// model unchanged when `labelling` does not fit it (another model's result).
[[nodiscard]] MarkerSetModel calibrate_model(const MarkerSetModel& model,
                                             const FrameLabelling& labelling);

/// How a take is labelled from its best frames.
struct TakeLabellingOptions {
  MarkerSetLabellingOptions frame{};
  std::size_t candidates = 12;  ///< Frames fitted, spread over the take.
  /// Frames either side over which the direction of motion is measured (the cloud's centroid);
  /// a subject moving faster than 0.2 m/s over them gets that facing as a hint. 0: no hint.
  std::size_t motion_frames = 10;
  /// How many of the best candidates are cross-validated by calibration (0: none, the best
  /// candidate's labels are taken as they are).
  std::size_t calibration_candidates = 3;
  /// A candidate frame's point is kept only when some point of the previous frame and some of
  /// the next have their midpoint within this distance of it (metres; markers move smoothly,
  /// ghosts flicker). 0: every point is kept.
  double smoothness_m = 0.015;
  /// Frames (10 per second of the take around the cross-validated frame, those with at least ¾
  /// of the most points; at most the take's usable frames) labelled by the winning calibration
  /// for the vote (a candidate frame keeps its cross-validation fit): the take is tracked
  /// (track_markers, or the caller's tracking) and each trajectory is named by most of its
  /// labelled frames. 0: no vote (the cross-validated frame's own labels are returned, as before
  /// the vote existed).
  std::size_t vote_frames = 40;
  /// A trajectory votes when it has at least this many samples (TrackOptions::min_length's
  /// default): shorter ones, which a caller's tracking with a small min_trajectory reports, are
  /// ghost flicker.
  std::size_t vote_min_samples = 4;
  /// Frames fitted at the same time (candidates, cross-validation, vote; core::parallel_for);
  /// 0: the hardware's count. The labels do not depend on it.
  int threads = 0;

  /// As MarkerSetLabellingOptions::validate, and kInvalidArgument when candidates is 0 or
  /// smoothness_m is negative or not finite.
  [[nodiscard]] core::Result<void> validate() const;
};

/// The labelling chosen for a take.
struct TakeLabelling {
  std::size_t frame = 0;  ///< The frame whose labels seed the take.
  /// Its labels (a template for tracking). After a vote, the assignment (marker_of_point,
  /// point_of_marker, labels, assigned) is the vote's; rms_m, scale, pose, joints, model
  /// markers and cost stay those of that frame's fit by the winning calibration.
  FrameLabelling labelling{};
  std::vector<std::size_t> candidate_frames{};  ///< The frames fitted, in frame order.
  /// Per candidate: RMS deviation (metres) of its distances between markers riding the same
  /// joint from the candidates' median (how much it disagrees with the others).
  std::vector<double> inconsistency_m{};
};

/// Labels a take of unlabelled points (`points`: any column names, every frame's points in any
/// order, NaN where none — what `mocap reconstruct` writes): fits several frames (those with the
/// most points, spread over the take) and ranks them, among those with the most markers
/// assigned, by how consistent their labels are with the others' (distances between markers on
/// one segment agree) plus the fit's RMS. Then cross-validates the best few: the model calibrated
/// on each (calibrate_model) labels the other candidates; the calibration under which the others
/// fit best (lowest median cost) wins, and the frame it labels best (of those with the most
/// markers) is labelled by that calibrated model. Then the vote (`vote_frames` > 0): the take is
/// tracked (track_markers, min_trajectory = min_length), `vote_frames` frames around that frame
/// (10 per second) are labelled by the winning calibration (a candidate frame keeps its fit from
/// the cross-validation), each trajectory counts the names its
/// points get; at each voting frame the trajectories seen there take names by a global assignment
/// maximising their votes (a name needs 2 votes and over a fifth of the trajectory's labelled
/// frames; a point in no trajectory or without such a name stays unlabelled), and the frame whose
/// names are the most certain (most named, fewest well-seen trajectories left unnamed, then the
/// largest vote shares) is returned; if tracking fails, the cross-validated frame stands. Fails
/// with kInvalidArgument for invalid options or trajectories (MarkerTrajectories::validate), and
/// when no frame holds 3 points. Cost: at most candidates · (1 + calibration_candidates) frame
/// fits (a calibration that can no longer win stops labelling the others: once more than half of
/// their costs reach the best median so far), plus the voting frames that were not candidates,
/// plus one tracking of the take (none for the overload below): 1–4.5 s of CPU for the test
/// takes of docs/mocap.md, 9–13 s for takes of 4,000 frames.
[[nodiscard]] core::Result<TakeLabelling> label_take(const MarkerSetModel& model,
                                                     const MarkerTrajectories& points,
                                                     const TakeLabellingOptions& options = {});

/// label_take with the vote over the caller's tracking of the same points: `tracked` is
/// track_markers' result on `points` (every position one of the points', unchanged; any
/// TrackOptions, e.g. min_trajectory = 1 for label_markers), so that a pipeline tracks the take
/// once. Trajectories of fewer than `vote_min_samples` samples do not vote. Tracked with
/// TrackOptions{} but for a min_trajectory ≤ min_length (1, as label_markers wants), the result
/// equals label_take(model, points, options)'s.
/// Fails as label_take does, and with kInvalidArgument when `tracked` is invalid or its frame
/// count is not the points'.
[[nodiscard]] core::Result<TakeLabelling> label_take(const MarkerSetModel& model,
                                                     const MarkerTrajectories& points,
                                                     const MarkerTrajectories& tracked,
                                                     const TakeLabellingOptions& options = {});

}  // namespace kinema::mocap
