#include "kinema/io/observations.hpp"

#include <algorithm>
#include <optional>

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

}  // namespace kinema::io
