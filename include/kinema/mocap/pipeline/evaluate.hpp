#pragma once
/// @file
/// A reconstruction judged against the ground truth of a simulated take: per camera the
/// calibration's RMS and its pose error, the detection's recall, precision and centroid error on
/// isolated visible markers, the 3-D error of every marker seen by two cameras or more,
/// completeness, gaps (with examples) and ghosts. What report.json holds (io/take.hpp writes it;
/// docs/report.schema.json).
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "kinema/mocap/pipeline/capture.hpp"
#include "kinema/mocap/pipeline/reconstruct.hpp"

namespace kinema::mocap {

/// Mean, 95th percentile and maximum of a set of errors (in the unit the field names); zeros when
/// empty.
struct ErrorSummary {
  double mean = 0.0;
  double p95 = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
[[nodiscard]] ErrorSummary summarise_errors(std::span<const double> errors);

struct CameraEvaluation {
  std::string name{};
  double rms_px = 0.0;  ///< The calibration's RMS over the camera's wand observations.
  /// Against the true camera of the same name (absent when the truth has none).
  bool compared = false;
  double position_error_m = 0.0;    ///< Distance between the centres.
  double rotation_error_rad = 0.0;  ///< Angle between the orientations.
  double focal_error_px = 0.0;      ///< fx calibrated − fx true.
};

struct DetectionEvaluation {
  std::size_t merged = 0;            ///< Blobs of two touching markers.
  double detect_us_per_image = 0.0;  ///< Detection time per frame (microseconds).
  /// Against the projections of the visible markers (when the truth has them).
  bool compared = false;
  /// Isolated visible markers (no other within both radii + 2 px) found within radius + 1 px.
  double recall = 0.0;
  /// Detections within radius + 1 px of a visible marker.
  double precision = 0.0;
  ErrorSummary centroid_error_px{};  ///< Of the isolated markers found (pixels).
};

/// A marker seen by two cameras or more but not reconstructed.
struct GapExample {
  std::size_t frame = 0;
  std::string marker{};
  int cameras = 0;  ///< How many cameras saw it.
};

struct MarkerEvaluation {
  std::size_t expected = 0;                ///< Marker-frames seen by ≥ 2 cameras.
  std::size_t reconstructed = 0;           ///< Of those, a point within 1 cm.
  double completeness = 0.0;               ///< reconstructed / expected.
  std::size_t gaps = 0;                    ///< expected − reconstructed.
  std::vector<GapExample> gap_examples{};  ///< The first 10.
  std::size_t ghosts = 0;                  ///< Points within 1 cm of no marker.
  double ghost_rate = 0.0;                 ///< ghosts / points.
  ErrorSummary error_m{};                  ///< 3-D error of the reconstructed (metres).
};

/// The tracking, labelling and filling of a reconstruction (Reconstruction::tracked).
struct TrackingEvaluation {
  std::size_t trajectories = 0;       ///< Columns written (the set's names, then T1…).
  std::size_t named = 0;              ///< Set names that received samples.
  std::size_t seed_frame = 0;         ///< The frame whose fitted labels seeded the take.
  std::size_t swaps_repaired = 0;     ///< Tracker and labeller cuts where rigid partners broke.
  std::size_t unlabelled_points = 0;  ///< Reconstructed points in no named column.
  std::size_t gaps = 0;               ///< Gaps of the named markers.
  std::size_t gaps_filled = 0;
  double seconds = 0.0;  ///< Wall time of tracking, labelling and filling.
  /// Against the true markers (by name; absent when the truth has none or names none of them).
  bool compared = false;
  /// True marker-frames that were reconstructed (a point within 1 cm of the true marker).
  std::size_t samples = 0;
  std::size_t correct = 0;  ///< Of those, the column of the marker's name within 1 cm of it.
  /// Samples of a named column (before filling) farther than 1 cm from that marker's truth: a
  /// point given the wrong name.
  std::size_t wrong = 0;
  double label_accuracy = 0.0;  ///< correct / samples.
};

/// The whole report.
/// A fitted skeleton against the truth (mocap/pipeline/solve_take.hpp, evaluate_skeleton).
struct SkeletonEvaluation {
  std::size_t joints = 0;             ///< Joints compared (named by both).
  ErrorSummary joint_position_m{};    ///< Per joint and frame: MPJPE (metres).
  ErrorSummary bone_direction_rad{};  ///< Per bone and frame: angle to the true bone (radians).
  ErrorSummary bone_length_m{};       ///< Per bone: |fitted − true| length (metres).
  double floor_penetration_m = 0.0;   ///< Deepest contact marker below the floor (≥ 0).
};

struct Report {
  std::size_t frames = 0;
  bool from_images = false;  ///< Detected in frames (else the take's blobs).
  double calibration_rms_px = 0.0;
  int calibration_frames_used = 0;
  double wand_length_mean_error_m = 0.0;
  double wand_length_rms_error_m = 0.0;
  double lframe_rms_m = 0.0;
  double calibration_seconds = 0.0;
  std::size_t points = 0;
  std::size_t ghosts_rejected = 0;  ///< Candidates the correspondence refused (too few rays).
  double match_ms_per_frame = 0.0;
  std::vector<CameraEvaluation> cameras{};
  std::optional<DetectionEvaluation> detection{};  ///< When detected in frames.
  std::optional<MarkerEvaluation> markers_3d{};    ///< When the truth has markers to compare.
  std::optional<TrackingEvaluation> tracking{};    ///< When the reconstruction was tracked.
  std::optional<SkeletonEvaluation> skeleton{};    ///< When a skeleton was fitted (mocap solve).
  std::string tracking_error{};  ///< Why a tracking that was asked for did not run.
  /// Why markers_3d is absent (empty when present).
  std::string ground_truth{};
};

/// Judges `reconstruction` against `truth`. Cameras are compared by name; the detection by camera
/// name and frame; the 3-D markers frame by frame, each marker with the nearest point within
/// 1 cm; the tracking (when the reconstruction has one) by marker name, against the true
/// markers that were reconstructed. The 2-D and 3-D comparisons need the truth's rig, markers and
/// labelled projections with the reconstruction's frame count and the same markers; otherwise
/// `ground_truth` says what is missing. Never fails. Cost: O(frames × markers × points + frames ×
/// cameras × markers²).
[[nodiscard]] Report evaluate(const Reconstruction& reconstruction, const GroundTruth& truth);

}  // namespace kinema::mocap
