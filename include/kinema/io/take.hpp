#pragma once
/// @file
/// Take directories (docs/mocap.md, "Take directories"): the one reader and writer of the
/// directory a capture take lives in — its manifest (`take.json`), the calibration takes, what
/// the cameras sent (blobs or frames), and for a simulated take its ground truth — and of the
/// directory a reconstruction is written to. JSON Schemas of every file: docs/*.schema.json.
///
/// The manifest (`take.json`): what was filmed and how, so that a reconstruction knows the wand,
/// the L-frame and the frame rate.
///
///   {"format": "kinema-take", "version": 1, "motion": "walk.bvh", "frame_rate": 120,
///    "frames": 278, "first_frame": 0, "marker_set": "full", "marker_diameter_m": 0.014,
///    "noise_px": 0.2, "seed": 1, "images": true, "cameras": ["cam1", …],
///    "wand": {"a": 0.12, "b": 0.24}, "lframe": [[x, y, z], …]}
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/marker_trajectories.hpp"
#include "kinema/mocap/pipeline/capture.hpp"
#include "kinema/mocap/pipeline/evaluate.hpp"
#include "kinema/mocap/pipeline/frame_source.hpp"
#include "kinema/mocap/pipeline/reconstruct.hpp"
#include "kinema/mocap/studio/simulate.hpp"
#include "kinema/skeleton/motion.hpp"

namespace kinema::io {

/// The manifest of a take (take.json).
struct TakeManifest {
  std::string motion{};     ///< The source motion's file name (informational).
  double frame_rate = 0.0;  ///< Frames per second (> 0).
  int frames = 0;           ///< Frames filmed (≥ 1).
  int first_frame = 0;      ///< The source motion's frame filmed first.
  std::string marker_set{};
  double marker_diameter_m = 0.014;
  double noise_px = 0.0;  ///< σ of the 2-D centroid noise in blobs.json (pixels).
  std::uint64_t seed = 1;
  bool images = false;  ///< images/<camera>/<frame>.png were rendered.
  std::vector<std::string> cameras{};
  double wand_a_m = 0.0;  ///< Wand spacings |AB|, |BC| (metres).
  double wand_b_m = 0.0;
  std::vector<math::Vec3> lframe{};  ///< L-frame markers in the world (metres).
};

/// Parses take.json. Fails with kParse at `name`:line:column for syntax, a missing or unknown
/// field, a wrong type, a non-positive rate, frame count or wand spacing, or an unknown format.
[[nodiscard]] core::Result<TakeManifest> parse_take_manifest(std::string_view text,
                                                             std::string_view name = "<take>");
[[nodiscard]] core::Result<TakeManifest> read_take_manifest(const std::filesystem::path& file);
/// Formats take.json; kInvalidArgument for values the reader would refuse.
[[nodiscard]] core::Result<std::string> format_take_manifest(const TakeManifest& manifest);
[[nodiscard]] core::Result<void> write_take_manifest(const std::filesystem::path& file,
                                                     const TakeManifest& manifest);

/// Joint centres per frame (joints.json of a simulated take): `{"frame_rate", "joints": [names],
/// "frames": [[[x, y, z], …], …]}`, metres, Z up. Fails with kParse at `name`:line:column.
[[nodiscard]] core::Result<mocap::MarkerTrajectories> parse_joints_json(
    std::string_view text, std::string_view name = "<joints>");
/// joints.json text (7 decimals). Fails with kInvalidArgument when the trajectories do not
/// validate or a position is not finite.
[[nodiscard]] core::Result<std::string> format_joints_json(const mocap::MarkerTrajectories& joints);

/// Why each marker is or is not seen, per frame and camera (visibility.json of a simulated take).
struct VisibilityTable {
  std::vector<std::string> cameras{};
  std::vector<std::string> markers{};
  /// [(frame · cameras + camera) · markers + marker], as mocap::Take::views.
  std::vector<mocap::Visibility> codes{};
  [[nodiscard]] std::size_t frame_count() const noexcept;
};
/// The visibility of every view of a filmed take.
[[nodiscard]] VisibilityTable visibility_of(const mocap::Take& take);
/// `{"codes": "…", "cameras": [...], "markers": [...], "frames": [{"<camera>": "vvoxb…"}, …]}`:
/// one letter per marker — v visible, o occluded by the body, x outside the image, b behind the
/// camera. Fails with kParse at `name`:line:column (unknown letters, strings of the wrong length,
/// a frame missing a camera).
[[nodiscard]] core::Result<VisibilityTable> parse_visibility_json(
    std::string_view text, std::string_view name = "<visibility>");
/// visibility.json text; kInvalidArgument when the codes do not cover frames × cameras × markers.
[[nodiscard]] core::Result<std::string> format_visibility_json(const VisibilityTable& table);

/// What a take directory holds. A recorded take has the manifest and the capture; a simulated
/// one also the truth, the joints, the visibility and the filmed motion (for scene.glb).
struct TakeDirectory {
  /// take.json. Its frame_rate, frames, cameras, wand and lframe are the capture's: write_take
  /// takes them from `capture`, read_take fills `capture` from them.
  TakeManifest manifest{};
  /// calibration/cameras.json (nominal rig), calibration/wand.json, calibration/lframe.json with
  /// calibration/lframe_observations.json, blobs.json, and the frames: images/<camera>/*.png and
  /// background/<camera>/*.png (the empty volume) as frame sources.
  mocap::CaptureTake capture{};
  /// cameras.json (the true rig), markers.trc (true 3-D markers), joints.json (true joint
  /// centres), projections.json (labelled projections of the visible markers); empty parts are
  /// not written (a recorded take has none).
  mocap::GroundTruth truth{};
  VisibilityTable visibility{};  ///< visibility.json; empty: none.
  /// The filmed motion (metres, Z up) for scene.glb — the figure and the true rig's cameras, a
  /// glTF for any viewer; written only (no frames: no scene).
  skeleton::Motion scene{};
};

/// How write_take writes frames.
struct TakeWriteOptions {
  int threads = 0;             ///< Frames rendered and encoded in parallel (0: all cores).
  int png_compression = 1;     ///< zlib level of the frames.
  mocap::Progress progress{};  ///< Lines while frames are written.
};

/// Reads a take directory: take.json, the nominal rig and the wand take are required, the L-frame
/// optional, and blobs.json or images/ (opened as a PNG frame source; background/ too when
/// present); the truth files, joints.json and visibility.json when present. Observation files
/// must be unlabelled and name cameras of the nominal rig. Fails with the first file's error
/// (kIo, kParse at file:line:column, kInvalidArgument located at the file).
[[nodiscard]] core::Result<TakeDirectory> read_take(const std::filesystem::path& dir);

/// Writes a take directory (created if needed), every file atomically: the manifest (with the
/// capture's frame rate, frame count, cameras, wand and L-frame), the calibration files, the
/// blobs, the truth and the simulated extras when present, scene.glb when `scene` has frames, and
/// the frames of `capture.images` and `capture.empty_volume` as PNG directories when set. Fails
/// with kInvalidArgument for data a reader would refuse, or kIo.
[[nodiscard]] core::Result<void> write_take(const std::filesystem::path& dir,
                                            const TakeDirectory& take,
                                            const TakeWriteOptions& options = {});

/// The paths a reconstruction output directory holds (what write_reconstruction writes).
struct ReconstructionFiles {
  std::string take{};    ///< The take directory, as given (reported).
  std::string output{};  ///< The output directory, as given (reported).
};

/// report.json text: `{"take", "output", "frames", "source", "calibration", "points",
/// "ghosts_rejected", "match_ms_per_frame", "detection", "cameras", "markers_3d" |
/// "ground_truth", "tracking" | "tracking_error"}` (docs/report.schema.json; lengths in
/// millimetres, angles in degrees as the keys say). `indent` < 0: one line.
[[nodiscard]] std::string format_report_json(const mocap::Report& report,
                                             const ReconstructionFiles& files, int indent = 2);

/// Writes a reconstruction into `dir` (created if needed): cameras.json (the calibrated rig),
/// markers.trc (7 decimals: the marker set's names, then T1…, gaps filled, when the reconstruction
/// was tracked; else the unlabelled points U1 … Un), points.trc (U1 … Un, when tracked),
/// detections.json (the detections, when detected in frames) and report.json. Every file
/// atomically. Fails with kIo or the writers' kInvalidArgument.
[[nodiscard]] core::Result<void> write_reconstruction(const std::filesystem::path& dir,
                                                      const mocap::Reconstruction& reconstruction,
                                                      const mocap::Report& report,
                                                      const ReconstructionFiles& files);

}  // namespace kinema::io
