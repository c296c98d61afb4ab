#include "kinema/io/observations.hpp"

#include <algorithm>
#include <optional>
#include <system_error>

#include "directory.hpp"
#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::json;

class ObservationReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  // [u, v] or [u, v, c] → an observation of `camera`; null or [] → nothing (not seen).
  core::Result<std::optional<mocap::Observation>> point(const json& j, const std::string& p,
                                                        int camera, int marker) const {
    if (j.is_null() || (j.is_array() && j.empty())) return std::optional<mocap::Observation>();
    if (!j.is_array() || (j.size() != 2 && j.size() != 3))
      return fail(p, fmt::format("a point is [u, v] or [u, v, confidence] (or null), found {}",
                                 describe(j)));
    KINEMA_GET(u, number(j[0], p + "/0"));
    KINEMA_GET(v, number(j[1], p + "/1"));
    mocap::Observation out{.camera = camera, .pixel = math::Vec2(*u, *v), .marker = marker};
    if (j.size() == 3) {
      KINEMA_GET(c, number(j[2], p + "/2"));
      if (*c < 0.0) return fail(p + "/2", "a confidence must not be negative");
      out.weight = *c;
    }
    return std::optional<mocap::Observation>(out);
  }

  core::Result<mocap::TakeObservations> document(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("observations are an object, found {}", describe(j)));
    if (auto e = only(j, "", {"frame_rate", "cameras", "markers", "frames"})) return *e;
    for (const char* key : {"cameras", "frames"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    mocap::TakeObservations out;
    if (j.contains("frame_rate")) {
      KINEMA_GET(rate, number(j["frame_rate"], "/frame_rate"));
      if (*rate < 0.0) return fail("/frame_rate", "the frame rate must not be negative");
      out.frame_rate = *rate;
    }
    KINEMA_GET(cams, names(j["cameras"], "/cameras", "camera"));
    if (cams->empty()) return fail("/cameras", "at least one camera is needed");
    out.cameras = std::move(*cams);
    if (j.contains("markers")) {
      KINEMA_GET(markers, names(j["markers"], "/markers", "marker"));
      if (markers->empty())
        return fail("/markers",
                    "a labelled file lists at least one marker (leave \"markers\" out for "
                    "unlabelled blobs)");
      out.markers = std::move(*markers);
    }
    const json& frames = j["frames"];
    if (!frames.is_array())
      return fail("/frames",
                  fmt::format("expected an array of frames, found {}", describe(frames)));
    out.frames.reserve(frames.size());
    std::vector<mocap::ObservationFrame> per_camera(out.cameras.size());
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string fp = fmt::format("/frames/{}", f);
      const json& frame = frames[f];
      if (!frame.is_object())
        return fail(fp, fmt::format("a frame is an object of cameras, found {}", describe(frame)));
      for (auto& list : per_camera) list.clear();
      for (const auto& [camera, points] : frame.items()) {
        const auto it = std::find(out.cameras.begin(), out.cameras.end(), camera);
        const std::string cp = fp + "/" + camera;
        if (it == out.cameras.end())
          return fail(cp, fmt::format("'{}' is not one of the listed cameras", camera));
        if (!points.is_array())
          return fail(cp, fmt::format("expected an array of points, found {}", describe(points)));
        if (out.labelled() && points.size() != out.markers.size())
          return fail(cp, fmt::format("a labelled frame lists one point per marker: {}, not {}",
                                      out.markers.size(), points.size()));
        const auto c = static_cast<int>(it - out.cameras.begin());
        auto& list = per_camera[static_cast<std::size_t>(c)];
        for (std::size_t i = 0; i < points.size(); ++i) {
          const int marker = out.labelled() ? static_cast<int>(i) : mocap::kUnlabelled;
          KINEMA_GET(pt, point(points[i], fmt::format("{}/{}", cp, i), c, marker));
          if (*pt) list.push_back(**pt);
        }
      }
      // Camera by camera, in camera order (a file may list them in any order).
      mocap::ObservationFrame joined;
      for (const auto& list : per_camera) joined.insert(joined.end(), list.begin(), list.end());
      out.frames.push_back(std::move(joined));
    }
    return out;
  }
};

}  // namespace

core::Result<mocap::TakeObservations> parse_observations_json(std::string_view text,
                                                              std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return ObservationReader(text, name).document(*document);
}

core::Result<mocap::TakeObservations> read_observations_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_observations_json(*text, file.string());
}

core::Result<std::string> format_observations_json(const mocap::TakeObservations& o) {
  if (o.cameras.empty()) return core::invalid_argument("observations need at least one camera");
  KINEMA_TRY(o.validate());
  const auto point = [](const mocap::Observation& p) {
    return fmt::format("[{}, {}, {}]", p.pixel.x(), p.pixel.y(), p.weight);
  };
  std::string out = "{\n";
  out += fmt::format("  \"frame_rate\": {},\n", o.frame_rate);
  out += fmt::format("  \"cameras\": {},\n", json(o.cameras).dump());
  if (o.labelled()) out += fmt::format("  \"markers\": {},\n", json(o.markers).dump());
  out += "  \"frames\": [";
  std::vector<std::string> slots;
  for (std::size_t f = 0; f < o.frames.size(); ++f) {
    out += f == 0 ? "\n    {" : ",\n    {";
    bool first_camera = true;
    for (std::size_t c = 0; c < o.cameras.size(); ++c) {
      std::string points;
      if (o.labelled()) {
        slots.assign(o.markers.size(), "null");
        for (const mocap::Observation& p : o.frames[f])
          if (static_cast<std::size_t>(p.camera) == c)
            slots[static_cast<std::size_t>(p.marker)] = point(p);
        for (std::size_t m = 0; m < slots.size(); ++m) points += (m ? ", " : "") + slots[m];
      } else {
        for (const mocap::Observation& p : o.frames[f])
          if (static_cast<std::size_t>(p.camera) == c)
            points += (points.empty() ? "" : ", ") + point(p);
        if (points.empty()) continue;
      }
      out += fmt::format("{}{}: [{}]", first_camera ? "" : ", ", json(o.cameras[c]).dump(), points);
      first_camera = false;
    }
    out += "}";
  }
  out += o.frames.empty() ? "]\n}\n" : "\n  ]\n}\n";
  return out;
}

core::Result<void> write_observations_json(const std::filesystem::path& file,
                                           const mocap::TakeObservations& observations) {
  KINEMA_GET(text, format_observations_json(observations));
  return core::write_file_atomic(file, *text);
}

core::Result<mocap::TakeObservations> read_blobs_json(const std::filesystem::path& file,
                                                      std::span<const mocap::Camera> rig) {
  KINEMA_GET(obs, read_observations_json(file));
  if (obs->labelled())
    return core::invalid_argument("blobs are unlabelled observations (leave \"markers\" out)",
                                  {.file = file.string()});
  return mocap::to_rig_order(*obs, rig, {.file = file.string()});
}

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
    return core::make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("unknown keypoint model '{}'; kinema knows body_25b, body_25 and coco", name));
  }
  for (const auto& [n, i] : entries) {
    m.marker_names.emplace_back(n);
    m.keypoint_index.push_back(i);
  }
  return m;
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
    std::string camera = dir.filename().string();
    if (camera.size() > 5 && camera.ends_with("_json")) camera.resize(camera.size() - 5);
    const auto c = static_cast<int>(out.cameras.size());
    out.cameras.push_back(camera);
    KINEMA_GET(files, detail::sorted_files(dir, ".json"));
    std::vector<mocap::ObservationFrame> frames;
    for (const auto& file : *files) {
      KINEMA_GET(text, core::read_file(file));
      KINEMA_GET(people, parse_openpose_json(*text, file.string()));
      mocap::ObservationFrame markers;
      if (static_cast<std::size_t>(options.person) < people->size()) {
        const auto& person = (*people)[static_cast<std::size_t>(options.person)];
        if (person.keypoint_count != 0 && person.keypoint_count != model.keypoint_count) {
          core::SourceLocation loc = locate_json_pointer(
              *text, fmt::format("/people/{}/pose_keypoints_2d", options.person), file.string());
          return core::make_error(
              ErrorCode::kParse,
              fmt::format("the person has {} keypoints; the {} model has {}", person.keypoint_count,
                          model.name, model.keypoint_count),
              loc);
        }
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
    per_camera.push_back(std::move(frames));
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
