// The simulated take's own JSON files: joints.json and visibility.json (io/take.hpp).
#include <fmt/format.h>

#include <cmath>

#include "json_reader.hpp"

#include "kinema/io/take.hpp"

namespace kinema::io {
namespace {

using detail::json;

constexpr std::string_view kCodes = "voxb";  // in mocap::Visibility's order
constexpr std::string_view kCodesText =
    "v visible, o occluded by the body, x outside the image, b behind the camera";

class TakeFileReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<mocap::MarkerTrajectories> joints(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("joints.json is an object, found {}", describe(j)));
    if (auto e = only(j, "", {"frame_rate", "joints", "frames"})) return *e;
    for (const char* key : {"frame_rate", "joints", "frames"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    KINEMA_GET(rate, number(j["frame_rate"], "/frame_rate"));
    if (!(*rate > 0.0)) return fail("/frame_rate", "the frame rate must be positive");
    KINEMA_GET(names_, names(j["joints"], "/joints", "joint"));
    const json& frames = j["frames"];
    if (!frames.is_array())
      return fail("/frames",
                  fmt::format("expected an array of frames, found {}", describe(frames)));
    mocap::MarkerTrajectories out = mocap::make_trajectories(*names_, frames.size(), *rate);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string fp = fmt::format("/frames/{}", f);
      if (!frames[f].is_array() || frames[f].size() != out.markers.size())
        return fail(fp, fmt::format("a frame lists one [x, y, z] per joint: {}, found {}",
                                    out.markers.size(), describe(frames[f])));
      for (std::size_t k = 0; k < out.markers.size(); ++k) {
        KINEMA_GET(p, vec3(frames[f][k], fmt::format("{}/{}", fp, k)));
        out.at(f, k) = *p;
      }
    }
    if (auto v = out.validate(); !v) return fail("/joints", v.error().message);
    return out;
  }

  core::Result<VisibilityTable> visibility(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("visibility.json is an object, found {}", describe(j)));
    if (auto e = only(j, "", {"codes", "cameras", "markers", "frames"})) return *e;
    for (const char* key : {"cameras", "markers", "frames"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    if (j.contains("codes")) KINEMA_TRY(string(j["codes"], "/codes"));
    VisibilityTable out;
    KINEMA_GET(cameras, names(j["cameras"], "/cameras", "camera"));
    KINEMA_GET(markers, names(j["markers"], "/markers", "marker"));
    out.cameras = std::move(*cameras);
    out.markers = std::move(*markers);
    const json& frames = j["frames"];
    if (!frames.is_array())
      return fail("/frames",
                  fmt::format("expected an array of frames, found {}", describe(frames)));
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string fp = fmt::format("/frames/{}", f);
      const json& frame = frames[f];
      if (!frame.is_object())
        return fail(fp, fmt::format("a frame is an object of cameras, found {}", describe(frame)));
      if (frame.size() != out.cameras.size())
        return fail(fp, fmt::format("a frame lists every camera: {}, found {}", out.cameras.size(),
                                    frame.size()));
      for (const std::string& camera : out.cameras) {
        const std::string cp = fp + "/" + camera;
        if (!frame.contains(camera)) return fail(fp, fmt::format("camera '{}' is missing", camera));
        KINEMA_GET(codes, string(frame[camera], cp));
        if (codes->size() != out.markers.size())
          return fail(cp, fmt::format("one code per marker: {} letters, found {}",
                                      out.markers.size(), codes->size()));
        for (char c : *codes) {
          const std::size_t k = kCodes.find(c);
          if (k == std::string_view::npos)
            return fail(cp, fmt::format("'{}' is no visibility code ({})", c, kCodesText));
          out.codes.push_back(static_cast<mocap::Visibility>(k));
        }
      }
    }
    return out;
  }
};

}  // namespace

std::size_t VisibilityTable::frame_count() const noexcept {
  const std::size_t per_frame = cameras.size() * markers.size();
  return per_frame == 0 ? 0 : codes.size() / per_frame;
}

VisibilityTable visibility_of(const mocap::Take& take) {
  VisibilityTable out;
  for (const mocap::Camera& c : take.cameras) out.cameras.push_back(c.name);
  out.markers = take.marker_names;
  out.codes.reserve(take.views.size());
  for (const mocap::MarkerView& v : take.views) out.codes.push_back(v.visibility);
  return out;
}

core::Result<mocap::MarkerTrajectories> parse_joints_json(std::string_view text,
                                                          std::string_view name) {
  KINEMA_GET(document, detail::parse_json_document(text, name));
  return TakeFileReader(text, name).joints(*document);
}

core::Result<std::string> format_joints_json(const mocap::MarkerTrajectories& joints) {
  KINEMA_TRY(joints.validate());
  const std::size_t n = joints.markers.size();
  std::string out = fmt::format("{{\n  \"frame_rate\": {},\n  \"joints\": {},\n  \"frames\": [",
                                joints.frame_rate, json(joints.markers).dump());
  for (std::size_t f = 0; f < joints.frame_count(); ++f) {
    out += f == 0 ? "\n    [" : ",\n    [";
    for (std::size_t j = 0; j < n; ++j) {
      const math::Vec3& p = joints.at(f, j);
      if (!p.allFinite())
        return core::invalid_argument(
            fmt::format("joint '{}' at frame {} is not finite", joints.markers[j], f));
      out += fmt::format("{}[{:.7f}, {:.7f}, {:.7f}]", j == 0 ? "" : ", ", p.x(), p.y(), p.z());
    }
    out += "]";
  }
  out += "\n  ]\n}\n";
  return out;
}

core::Result<VisibilityTable> parse_visibility_json(std::string_view text, std::string_view name) {
  KINEMA_GET(document, detail::parse_json_document(text, name));
  return TakeFileReader(text, name).visibility(*document);
}

core::Result<std::string> format_visibility_json(const VisibilityTable& table) {
  const std::size_t per_frame = table.cameras.size() * table.markers.size();
  if (per_frame == 0 || table.codes.size() % per_frame != 0)
    return core::invalid_argument(
        fmt::format("{} visibility codes do not cover frames of {} cameras × {} markers",
                    table.codes.size(), table.cameras.size(), table.markers.size()));
  std::string out = fmt::format(
      "{{\n  \"codes\": \"{}\",\n  \"cameras\": {},\n  \"markers\": {},\n  \"frames\": [",
      kCodesText, json(table.cameras).dump(), json(table.markers).dump());
  const std::size_t n_markers = table.markers.size();
  for (std::size_t f = 0; f < table.frame_count(); ++f) {
    out += f == 0 ? "\n    {" : ",\n    {";
    for (std::size_t c = 0; c < table.cameras.size(); ++c) {
      std::string codes;
      for (std::size_t m = 0; m < n_markers; ++m) {
        const auto v =
            static_cast<std::size_t>(table.codes[(f * table.cameras.size() + c) * n_markers + m]);
        if (v >= kCodes.size()) return core::invalid_argument("a visibility code is out of range");
        codes += kCodes[v];
      }
      out += fmt::format("{}{}: \"{}\"", c == 0 ? "" : ", ", json(table.cameras[c]).dump(), codes);
    }
    out += "}";
  }
  out += "\n  ]\n}\n";
  return out;
}

}  // namespace kinema::io
