#pragma once
/// @file
/// 2-D observations of a capture — what the cameras saw, per frame and camera — read from
/// kinema's observation JSON or from a directory of OpenPose JSON files per camera (the layout
/// of Pose2Sim's projects), ready for mocap::triangulate.
///
/// Pixels as in mocap/camera/camera.hpp (origin at the centre of the top-left pixel; OpenPose
/// and OpenCV agree). A missing point has a NaN pixel.
///
/// kinema's observation JSON (docs/mocap.md, "Observation files"):
///   {"frame_rate": 60, "cameras": ["cam_01", …], "markers": ["RHip", …],
///    "frames": [{"cam_01": [[u, v, confidence], null, …], …}, …]}
/// With "markers" each camera's list has one entry per marker (null or [] when unseen): labelled
/// points. Without it a camera's list holds any number of blobs: unlabelled points. A confidence
/// may be left out ([u, v]) and is then 1. A camera absent from a frame saw nothing.
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/result.hpp"
#include "kinema/math/types.hpp"

namespace kinema::io {

/// One 2-D point: a pixel (NaN when missing) and a confidence (OpenPose likelihood, blob quality).
struct Point2d {
  math::Vec2 pixel = math::Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  double confidence = 1.0;
  [[nodiscard]] bool present() const noexcept { return pixel.allFinite(); }
};

/// Observations of a take.
struct Observations2d {
  double frame_rate = 0.0;             ///< Frames per second; 0 when the source does not say.
  std::vector<std::string> cameras{};  ///< Camera names (matched to a rig's by name).
  std::vector<std::string> markers{};  ///< Marker names; empty for unlabelled observations.
  /// frames[f][c]: the points camera c saw at frame f — labelled: markers.size() entries in
  /// marker order; unlabelled: the blobs, in no particular order.
  std::vector<std::vector<std::vector<Point2d>>> frames{};

  [[nodiscard]] bool labelled() const noexcept { return !markers.empty(); }
  [[nodiscard]] std::size_t frame_count() const noexcept { return frames.size(); }
};

/// Parses kinema's observation JSON. Fails with kParse at `name`:line:column: syntax, a missing or
/// unknown field, a frame naming an unknown camera, a labelled list whose length is not the marker
/// count, a point that is not [u, v] or [u, v, c] of finite numbers.
[[nodiscard]] core::Result<Observations2d> parse_observations_json(
    std::string_view text, std::string_view name = "<observations>");
[[nodiscard]] core::Result<Observations2d> read_observations_json(
    const std::filesystem::path& file);
/// kinema's observation JSON (missing points as null, numbers shortest round-trip).
[[nodiscard]] core::Result<std::string> format_observations_json(
    const Observations2d& observations);
[[nodiscard]] core::Result<void> write_observations_json(const std::filesystem::path& file,
                                                         const Observations2d& observations);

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
[[nodiscard]] core::Result<Observations2d> read_openpose_directory(
    const std::filesystem::path& directory, const KeypointModel& model,
    const OpenPoseReadOptions& options = {});

/// Parses one OpenPose JSON file: the people's pose_keypoints_2d as points (x, y, likelihood)
/// (a person without keypoints — Pose2Sim's {} for one it could not associate — is empty),
/// likelihood-0 keypoints missing. Fails like read_openpose_directory.
[[nodiscard]] core::Result<std::vector<std::vector<Point2d>>> parse_openpose_json(
    std::string_view text, std::string_view name = "<openpose>");

}  // namespace kinema::io
