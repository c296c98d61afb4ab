// OpenPose's JSON output (one file per camera and frame, Pose2Sim's layout): the keypoint models
// that name its keypoints, one file's people, and a directory of cameras as observations.
#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "directory.hpp"
#include "json_reader.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/observations.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::json;

KeypointModel identity_model(std::string name, std::vector<std::string> names) {
  KeypointModel m;
  m.name = std::move(name);
  m.keypoint_count = static_cast<int>(names.size());
  m.marker_names = std::move(names);
  for (int k = 0; k < m.keypoint_count; ++k) m.keypoint_index.push_back(k);
  return m;
}

// The camera name of an OpenPose sub-directory: its name less a trailing "_json".
std::string camera_of(const std::filesystem::path& dir) {
  std::string camera = dir.filename().string();
  if (camera.size() > 5 && camera.ends_with("_json")) camera.resize(camera.size() - 5);
  return camera;
}

// "the person has 15 keypoints; the body_25b model has 25" at the person's keypoint array.
core::Error count_mismatch(const std::string& text, const std::filesystem::path& file, int person,
                           int count, const KeypointModel& model) {
  const core::SourceLocation loc =
      locate_json_pointer(text, fmt::format("/people/{}/pose_keypoints_2d", person), file.string());
  const std::string expected =
      model.name == "names" ? fmt::format("{} keypoint names were given", model.keypoint_count)
                            : fmt::format(
                                  "the {} model has {} (the automatic model reads any "
                                  "count)",
                                  model.name, model.keypoint_count);
  return core::make_error(ErrorCode::kParse,
                          fmt::format("the person has {} keypoints; {}", count, expected), loc);
}

// One camera's frames: the person's keypoints of each file as markers of camera `c`.
core::Result<std::vector<mocap::ObservationFrame>> read_camera(const std::filesystem::path& dir,
                                                               int c, const KeypointModel& model,
                                                               const std::vector<int>& marker_of,
                                                               const OpenPoseReadOptions& options) {
  KINEMA_GET(files, detail::sorted_files(dir, ".json"));
  std::vector<mocap::ObservationFrame> frames;
  frames.reserve(files->size());
  for (const auto& file : *files) {
    KINEMA_GET(text, core::read_file(file));
    KINEMA_GET(people, parse_openpose_json(*text, file.string()));
    mocap::ObservationFrame markers;
    if (static_cast<std::size_t>(options.person) < people->size()) {
      const auto& person = (*people)[static_cast<std::size_t>(options.person)];
      if (person.keypoint_count != 0 && person.keypoint_count != model.keypoint_count)
        return count_mismatch(*text, file, options.person, person.keypoint_count, model);
      for (const mocap::Observation& k : person.keypoints) {
        const int m = marker_of[static_cast<std::size_t>(k.marker)];
        if (m != mocap::kUnlabelled)
          markers.push_back({.camera = c, .pixel = k.pixel, .weight = k.weight, .marker = m});
      }
      // In marker order, as kinema's files list them.
      std::sort(markers.begin(), markers.end(),
                [](const auto& a, const auto& b) { return a.marker < b.marker; });
    }
    frames.push_back(std::move(markers));
  }
  return frames;
}

}  // namespace

core::Result<KeypointModel> keypoint_model(std::string_view name) {
  KeypointModel m;
  m.name = std::string(name);
  using Entry = std::pair<const char*, int>;
  std::vector<Entry> entries;
  if (name == "body_25b") {
    m.keypoint_count = 25;
    entries = {{"RHip", 12},      {"RKnee", 14},   {"RAnkle", 16},    {"RBigToe", 22},
               {"RSmallToe", 23}, {"RHeel", 24},   {"LHip", 11},      {"LKnee", 13},
               {"LAnkle", 15},    {"LBigToe", 19}, {"LSmallToe", 20}, {"LHeel", 21},
               {"Neck", 17},      {"Head", 18},    {"Nose", 0},       {"RShoulder", 6},
               {"RElbow", 8},     {"RWrist", 10},  {"LShoulder", 5},  {"LElbow", 7},
               {"LWrist", 9}};
  } else if (name == "body_25") {
    m.keypoint_count = 25;
    entries = {{"CHip", 8},     {"RHip", 9},       {"RKnee", 10},    {"RAnkle", 11},
               {"RBigToe", 22}, {"RSmallToe", 23}, {"RHeel", 24},    {"LHip", 12},
               {"LKnee", 13},   {"LAnkle", 14},    {"LBigToe", 19},  {"LSmallToe", 20},
               {"LHeel", 21},   {"Neck", 1},       {"Nose", 0},      {"RShoulder", 2},
               {"RElbow", 3},   {"RWrist", 4},     {"LShoulder", 5}, {"LElbow", 6},
               {"LWrist", 7}};
  } else if (name == "coco") {
    m.keypoint_count = 18;
    entries = {{"Nose", 0},      {"Neck", 1},   {"RShoulder", 2}, {"RElbow", 3},  {"RWrist", 4},
               {"LShoulder", 5}, {"LElbow", 6}, {"LWrist", 7},    {"RHip", 8},    {"RKnee", 9},
               {"RAnkle", 10},   {"LHip", 11},  {"LKnee", 12},    {"LAnkle", 13}, {"REye", 14},
               {"LEye", 15},     {"REar", 16},  {"LEar", 17}};
  } else {
    return core::make_error(ErrorCode::kInvalidArgument,
                            fmt::format("unknown keypoint model '{}'; kinema knows auto (any "
                                        "keypoint count), body_25b, body_25 and coco",
                                        name));
  }
  for (const auto& [n, i] : entries) {
    m.marker_names.emplace_back(n);
    m.keypoint_index.push_back(i);
  }
  return m;
}

KeypointModel generic_keypoint_model(int keypoint_count) {
  std::vector<std::string> names;
  for (int k = 0; k < keypoint_count; ++k) names.push_back(fmt::format("kp{}", k));
  return identity_model("generic", std::move(names));
}

core::Result<KeypointModel> named_keypoint_model(std::vector<std::string> names) {
  if (names.empty()) return core::invalid_argument("the list of keypoint names is empty");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    if (n.empty()) return core::invalid_argument(fmt::format("keypoint name {} is empty", i + 1));
    if (n.find_first_of("\t\n\r,") != std::string::npos)
      return core::invalid_argument(
          fmt::format("keypoint name {} ('{}') holds a tab, newline or comma", i + 1, n));
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), n) !=
        names.begin() + static_cast<std::ptrdiff_t>(i))
      return core::invalid_argument(fmt::format("keypoint name '{}' is listed twice", n));
  }
  return identity_model("names", std::move(names));
}

core::Result<KeypointModel> choose_keypoint_model(std::string_view name, int keypoint_count) {
  if (name != "auto") return keypoint_model(name);
  if (keypoint_count == 25) return keypoint_model("body_25b");
  if (keypoint_count == 18) return keypoint_model("coco");
  return generic_keypoint_model(std::max(0, keypoint_count));
}

core::Result<std::vector<OpenPosePerson>> parse_openpose_json(std::string_view text,
                                                              std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  const detail::JsonReader reader(text, name);
  const json& j = *document;
  if (!j.is_object() || !j.contains("people") || !j["people"].is_array())
    return reader.fail("", "an OpenPose file is an object with a \"people\" array");
  std::vector<OpenPosePerson> people;
  const json& list = j["people"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string p = fmt::format("/people/{}", i);
    const json& person = list[i];
    if (!person.is_object())
      return reader.fail(
          p, fmt::format("a person is an object, found {}", detail::JsonReader::describe(person)));
    OpenPosePerson out;
    if (!person.contains("pose_keypoints_2d")) {  // Pose2Sim writes {} for a person it could not
      people.push_back(std::move(out));           // associate
      continue;
    }
    const json& k = person["pose_keypoints_2d"];
    if (!k.is_array() || k.size() % 3 != 0 || k.size() / 3 > 100'000)
      return reader.fail(p + "/pose_keypoints_2d",
                         "pose_keypoints_2d is a flat array of x, y, likelihood triples");
    out.keypoint_count = static_cast<int>(k.size() / 3);
    for (int n = 0; n < out.keypoint_count; ++n) {
      double v[3];
      for (std::size_t c = 0; c < 3; ++c) {
        const std::size_t at = 3 * static_cast<std::size_t>(n) + c;
        auto x = reader.number(k[at], fmt::format("{}/pose_keypoints_2d/{}", p, at));
        if (!x) return x.error();
        v[c] = *x;
      }
      if (v[2] > 0.0)
        out.keypoints.push_back(
            {.camera = 0, .pixel = math::Vec2(v[0], v[1]), .weight = v[2], .marker = n});
    }
    people.push_back(std::move(out));
  }
  return people;
}

core::Result<int> openpose_keypoint_count(const std::filesystem::path& directory,
                                          const OpenPoseReadOptions& options) {
  if (options.person < 0)
    return core::make_error(ErrorCode::kInvalidArgument, "the person index must not be negative");
  KINEMA_GET(camera_dirs, detail::sorted_directories(directory));
  for (const auto& dir : *camera_dirs) {
    KINEMA_GET(files, detail::sorted_files(dir, ".json"));
    for (const auto& file : *files) {
      KINEMA_GET(text, core::read_file(file));
      KINEMA_GET(people, parse_openpose_json(*text, file.string()));
      if (static_cast<std::size_t>(options.person) < people->size() &&
          (*people)[static_cast<std::size_t>(options.person)].keypoint_count > 0)
        return (*people)[static_cast<std::size_t>(options.person)].keypoint_count;
    }
  }
  return core::invalid_argument(
      fmt::format("no OpenPose file in the camera sub-directories has person {} with keypoints",
                  options.person),
      {.file = directory.string()});
}

core::Result<mocap::TakeObservations> read_openpose_directory(
    const std::filesystem::path& directory, const KeypointModel& model,
    const OpenPoseReadOptions& options) {
  if (options.person < 0)
    return core::make_error(ErrorCode::kInvalidArgument, "the person index must not be negative");
  KINEMA_GET(camera_dirs, detail::sorted_directories(directory));
  if (camera_dirs->empty())
    return detail::io_error(
        directory,
        "no camera sub-directories (OpenPose output is one directory of JSON files per camera)");
  mocap::TakeObservations out;
  // The model's marker of each keypoint index (kUnlabelled for keypoints it does not use).
  std::vector<int> marker_of(static_cast<std::size_t>(std::max(0, model.keypoint_count)),
                             mocap::kUnlabelled);
  for (std::size_t m = 0; m < model.keypoint_index.size(); ++m) {
    const int k = model.keypoint_index[m];
    if (k >= 0 && static_cast<std::size_t>(k) < marker_of.size())
      marker_of[static_cast<std::size_t>(k)] = static_cast<int>(m);
  }
  std::vector<std::vector<mocap::ObservationFrame>> per_camera;  // [camera][frame]
  for (const auto& dir : *camera_dirs) {
    const auto c = static_cast<int>(out.cameras.size());
    out.cameras.push_back(camera_of(dir));
    KINEMA_GET(frames, read_camera(dir, c, model, marker_of, options));
    per_camera.push_back(std::move(*frames));
  }
  const std::size_t frame_count = per_camera.front().size();
  for (std::size_t c = 0; c < per_camera.size(); ++c) {
    if (per_camera[c].size() != frame_count) {
      core::SourceLocation loc;
      loc.file = (*camera_dirs)[c].string();
      return core::make_error(
          ErrorCode::kInvalidArgument,
          fmt::format("camera '{}' has {} frames, camera '{}' has {}", out.cameras[c],
                      per_camera[c].size(), out.cameras.front(), frame_count),
          loc);
    }
  }
  if (frame_count == 0)
    return detail::io_error(directory, "the camera directories hold no OpenPose JSON files");
  out.markers = model.marker_names;
  out.frames.resize(frame_count);
  for (std::size_t f = 0; f < frame_count; ++f)
    for (std::size_t c = 0; c < per_camera.size(); ++c)
      out.frames[f].insert(out.frames[f].end(), per_camera[c][f].begin(), per_camera[c][f].end());
  return out;
}

}  // namespace kinema::io
