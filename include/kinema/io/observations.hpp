#pragma once
/// @file
/// 2-D observations of a capture — what the cameras saw, per frame and camera
/// (mocap::TakeObservations, mocap/camera/observation.hpp) — read from kinema's observation JSON
/// or from a directory of OpenPose JSON files per camera (the layout of Pose2Sim's projects), and
/// written as kinema's observation JSON.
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

/// The keypoints of an OpenPose model written as markers: names, and each one's index in the
/// model's pose_keypoints_2d.
struct KeypointModel {
  std::string name{};
  int keypoint_count = 0;  ///< Keypoints per person in the model.
  std::vector<std::string> marker_names{};
  std::vector<int> keypoint_index{};
};

/// "body_25b" (OpenPose's experimental BODY_25B; the 21 markers Pose2Sim writes, in its order),
/// "body_25" (OpenPose's default; 21 markers with the mid-hip) or "coco" (18 keypoints, all).
/// kInvalidArgument for any other name, listing the known ones.
[[nodiscard]] core::Result<KeypointModel> keypoint_model(std::string_view name);

struct OpenPoseReadOptions {
  /// Which person of each file: OpenPose lists the people it found; Pose2Sim's associated files
  /// hold one. The first person is taken.
  int person = 0;
};

/// Reads a directory of OpenPose output, one sub-directory per camera (sorted by name; camera
/// names are the sub-directories' with a trailing "_json" dropped) holding one JSON file per frame
/// (sorted by name). `model` picks and names the markers. Frames are the files' positions in
/// order; every camera must hold the same number. A person absent from a file, or a keypoint of
/// likelihood 0 (OpenPose's "not found"), is a missing point. Fails with kIo for an unreadable
/// directory, kParse (file:line:column) for a file that is not OpenPose JSON or whose people have
/// the wrong keypoint count, kInvalidArgument when cameras disagree on the frame count.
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
