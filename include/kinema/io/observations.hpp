#pragma once
/// @file
/// 2-D observations of a capture — what the cameras saw, per frame and camera
/// (mocap::TakeObservations, mocap/camera/observation.hpp) — read from kinema's observation JSON
/// or from a directory of OpenPose JSON files per camera (the layout of Pose2Sim's projects; any
/// keypoint model), and written as kinema's observation JSON. DeepLabCut's CSV files:
/// io/deeplabcut.hpp.
///
/// Pixels as in mocap/camera/camera.hpp (origin at the centre of the top-left pixel; OpenPose
/// and OpenCV agree). A point that was not seen is no observation.
///
/// kinema's observation JSON (docs/mocap.md, "Observation files"):
///   {"frame_rate": 60, "cameras": ["cam_01", …], "markers": ["RHip", …],
///    "frames": [{"cam_01": [[u, v, confidence], null, …], …}, …]}
/// With "markers" each camera's list has one entry per marker (null or [] when unseen): labelled
/// points (observations with their marker's index as label). Without it a camera's list holds any
/// number of blobs: unlabelled points. A confidence (the observation's weight) may be left out
/// ([u, v]) and is then 1. A camera absent from a frame saw nothing. Schema:
/// docs/observations.schema.json.
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"
#include "kinema/mocap/camera/observation.hpp"

namespace kinema::io {

/// Parses kinema's observation JSON. Fails with kParse at `name`:line:column: syntax, a missing or
/// unknown field, a frame naming an unknown camera, a labelled list whose length is not the marker
/// count, a point that is not [u, v] or [u, v, c] of finite numbers.
/// Frames hold each camera's observations camera by camera, in the file's order.
[[nodiscard]] core::Result<mocap::TakeObservations> parse_observations_json(
    std::string_view text, std::string_view name = "<observations>");
[[nodiscard]] core::Result<mocap::TakeObservations> read_observations_json(
    const std::filesystem::path& file);
/// kinema's observation JSON: labelled files list every camera with one entry per marker (null
/// where unseen); unlabelled files list the cameras that saw something. Numbers shortest
/// round-trip. Fails with kInvalidArgument when mocap::TakeObservations::validate does.
[[nodiscard]] core::Result<std::string> format_observations_json(
    const mocap::TakeObservations& observations);
/// Writes format_observations_json atomically.
[[nodiscard]] core::Result<void> write_observations_json(
    const std::filesystem::path& file, const mocap::TakeObservations& observations);

/// Reads unlabelled observations (blobs: the wand's, the L-frame's, what cameras sent) of cameras
/// of `rig`, put in rig order (mocap::to_rig_order). Fails like read_observations_json, or with
/// kInvalidArgument located at the file when it is labelled or names a camera the rig lacks.
[[nodiscard]] core::Result<mocap::TakeObservations> read_blobs_json(
    const std::filesystem::path& file, std::span<const mocap::Camera> rig);

/// The keypoints of a 2-D pose model written as markers: names, and each one's index in the
/// model's pose_keypoints_2d.
struct KeypointModel {
  std::string name{};
  int keypoint_count = 0;  ///< Keypoints per person in the model.
  std::vector<std::string> marker_names{};
  std::vector<int> keypoint_index{};
};

/// "body_25b" (OpenPose's experimental BODY_25B; the 21 markers Pose2Sim writes, in its order),
/// "body_25" (OpenPose's default; 21 markers with the mid-hip) or "coco" (18 keypoints, all).
/// kInvalidArgument for any other name, listing the known ones (and "auto", which
/// choose_keypoint_model resolves).
[[nodiscard]] core::Result<KeypointModel> keypoint_model(std::string_view name);

/// Any model's keypoints (SLEAP, DeepLabCut, anipose, MMPose: animals, HALPE-26,
/// COCO-WholeBody-133, hands): `keypoint_count` markers "kp0", "kp1", … in index order, all kept.
/// Named "generic"; no markers for a count ≤ 0.
[[nodiscard]] KeypointModel generic_keypoint_model(int keypoint_count);

/// A model whose keypoints are `names`, in index order, all kept (`--keypoint-names`). Named
/// "names". kInvalidArgument when the list is empty or a name is empty, repeated or holds a tab,
/// newline or comma (a TRC column could not hold it).
[[nodiscard]] core::Result<KeypointModel> named_keypoint_model(std::vector<std::string> names);

/// The model for files of `keypoint_count` keypoints per person. "auto": 25 → body_25b (Pose2Sim's
/// default; name body_25 for OpenPose's default model), 18 → coco, any other count → the generic
/// model. A known name: keypoint_model's (its count is checked file by file when reading). Fails
/// like keypoint_model for an unknown name.
[[nodiscard]] core::Result<KeypointModel> choose_keypoint_model(std::string_view name,
                                                                int keypoint_count);

struct OpenPoseReadOptions {
  /// Which person of each file: OpenPose lists the people it found; Pose2Sim's associated files
  /// hold one. The first person is taken.
  int person = 0;
};

/// The keypoint count of the directory's people (read_openpose_directory's layout): the first
/// camera's first file, in sorted order, whose person `options.person` has keypoints. Reads files
/// until it finds one (usually the first). Fails like read_openpose_directory for an unreadable
/// directory or file, and with kInvalidArgument located at the directory when no file has that
/// person with keypoints.
[[nodiscard]] core::Result<int> openpose_keypoint_count(const std::filesystem::path& directory,
                                                        const OpenPoseReadOptions& options = {});

/// Reads a directory of OpenPose output, one sub-directory per camera (sorted by name; camera
/// names are the sub-directories' with a trailing "_json" dropped) holding one JSON file per frame
/// (sorted by name). `model` picks and names the markers. Frames are the files' positions in
/// order; every camera must hold the same number. A person absent from a file, or a keypoint of
/// likelihood 0 (OpenPose's "not found"), is a missing point. Fails with kIo for an unreadable
/// directory, kParse (file:line:column) for a file that is not OpenPose JSON or whose people have
/// a keypoint count other than the model's, kInvalidArgument when cameras disagree on the frame
/// count.
[[nodiscard]] core::Result<mocap::TakeObservations> read_openpose_directory(
    const std::filesystem::path& directory, const KeypointModel& model,
    const OpenPoseReadOptions& options = {});

/// One person of an OpenPose file.
struct OpenPosePerson {
  /// Keypoints the file gives the person (0 for Pose2Sim's {}, a person it could not associate).
  int keypoint_count = 0;
  /// The keypoints found (likelihood > 0) as observations of camera 0 labelled by their keypoint
  /// index, the likelihood as weight; likelihood-0 keypoints (OpenPose's "not found") are left out.
  std::vector<mocap::Observation> keypoints{};
};

/// Parses one OpenPose JSON file: its people's pose_keypoints_2d (x, y, likelihood triples).
/// Fails like read_openpose_directory.
[[nodiscard]] core::Result<std::vector<OpenPosePerson>> parse_openpose_json(
    std::string_view text, std::string_view name = "<openpose>");

}  // namespace kinema::io
