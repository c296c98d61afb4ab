#include "kinema/io/path_json.hpp"

#include <array>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/clip_json.hpp"

namespace kinema::io {
namespace {

using detail::json;
using math::Vec3;

class PathReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  // An array whose elements `element` reads (with their own pointers).
  template <class T, class Element>
  core::Result<std::vector<T>> array_of(const json& j, const std::string& pointer, const char* what,
                                        Element element) const {
    if (!j.is_array())
      return fail(pointer, fmt::format("expected an array of {}, found {}", what, describe(j)));
    std::vector<T> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
      auto v = element(j[i], fmt::format("{}/{}", pointer, i));
      if (!v) return v.error();
      out.push_back(*v);
    }
    return out;
  }

  core::Result<std::vector<Vec3>> points(const json& j, const std::string& pointer) const {
    return array_of<Vec3>(j, pointer, "[x, y, z]",
                          [this](const json& e, const std::string& p) { return vec3(e, p); });
  }

  // A keyed track in the clip format's track form (docs/clip-format.md, "Track"; `name` optional),
  // read by the clip reader; its errors are relocated to this document's pointer.
  core::Result<curve::Track> keyed_track(const json& j, const std::string& pointer,
                                         curve::TrackType type) const {
    if (!j.is_object())
      return fail(
          pointer,
          fmt::format("a keyed track is an object in the clip format's track form, found {}",
                      describe(j)));
    json wrapped = j;
    if (!wrapped.contains("name")) wrapped["name"] = "track";
    const json clip = {{"tracks", json::array({wrapped})}};
    auto built = build_clip_json(clip.dump(), "<track>");
    if (!built) {
      std::string message = built.error().message;
      std::string where = pointer;
      static constexpr std::string_view kPrefix = "/tracks/0";
      if (message.rfind(kPrefix, 0) == 0) {
        const std::size_t colon = message.find(": ");
        if (colon != std::string::npos) {
          where = pointer + message.substr(kPrefix.size(), colon - kPrefix.size());
          message = message.substr(colon + 2);
        }
      }
      return fail(where, message);
    }
    const curve::Track& track = built->tracks()[0];
    if (track.type() != type)
      return fail(pointer + "/type",
                  fmt::format("this track must be of type {}, not {}", curve::to_string(type),
                              curve::to_string(track.type())));
    return track;
  }

  core::Result<std::vector<double>> numbers(const json& j, const std::string& pointer) const {
    return array_of<double>(j, pointer, "numbers",
                            [this](const json& e, const std::string& p) { return number(e, p); });
  }

  // A required field.
  core::Result<const json*> field(const json& object, const std::string& pointer,
                                  const char* name) const {
    if (!object.contains(name)) return fail(pointer, fmt::format("missing field \"{}\"", name));
    return &object[name];
  }

  core::Result<path::Curve> curve(const json& j, const std::string& p) const;
  core::Result<PathSpec> spec(const json& j) const;

 private:
  core::Result<path::CoiTarget> coi(const json& f, const std::string& p) const;
  core::Result<void> frames(const json& f, PathSpec& spec) const;
  core::Result<path::BankingOptions> banking(const json& b) const;
  core::Result<void> speed(const json& s, PathSpec& spec) const;
};

core::Result<path::Curve> PathReader::curve(const json& j, const std::string& p) const {
  if (!j.is_object()) return fail(p, fmt::format("a curve is an object, found {}", describe(j)));
  KINEMA_GET(type_field, field(j, p, "type"));
  KINEMA_GET(type, string(**type_field, p + "/type"));
  core::Result<path::Curve> built = core::parse_error("");
  const auto pts = [&](const char* name) -> core::Result<std::vector<Vec3>> {
    auto f = field(j, p, name);
    if (!f) return f.error();
    return points(**f, p + "/" + name);
  };
  if (*type == "polyline" || *type == "bezier" || *type == "bspline" || *type == "catmull_rom") {
    const char* name = *type == "polyline" || *type == "catmull_rom" ? "points" : "control";
    if (auto e = only(j, p, {"type", name, "closed", "kind"})) return *e;
    KINEMA_GET(list, pts(name));
    bool closed = false;
    if (j.contains("closed")) {
      KINEMA_GET(c, boolean(j["closed"], p + "/closed"));
      closed = *c;
    }
    if (*type == "polyline") built = path::Curve::polyline(std::move(*list));
    if (*type == "bezier") built = path::Curve::bezier(std::move(*list));
    if (*type == "bspline") built = path::Curve::bspline(std::move(*list), closed);
    if (*type == "catmull_rom") {
      path::CatmullRomKind kind = path::CatmullRomKind::kCentripetal;
      if (j.contains("kind")) {
        KINEMA_GET(k, string(j["kind"], p + "/kind"));
        const auto parsed = path::parse_catmull_rom_kind(*k);
        if (!parsed)
          return fail(
              p + "/kind",
              fmt::format("unknown Catmull-Rom kind '{}'; use uniform, centripetal or chordal",
                          *k));
        kind = *parsed;
      }
      built = path::Curve::catmull_rom(std::move(*list), kind, closed);
    }
  } else if (*type == "hermite") {
    if (auto e = only(j, p, {"type", "points", "tangents"})) return *e;
    KINEMA_GET(list, pts("points"));
    KINEMA_GET(tangents, pts("tangents"));
    built = path::Curve::hermite(std::move(*list), std::move(*tangents));
  } else if (*type == "nurbs") {
    if (auto e = only(j, p, {"type", "degree", "control", "weights", "knots"})) return *e;
    KINEMA_GET(degree_field, field(j, p, "degree"));
    KINEMA_GET(degree, number(**degree_field, p + "/degree"));
    KINEMA_GET(control, pts("control"));
    KINEMA_GET(weights_field, field(j, p, "weights"));
    KINEMA_GET(weights, numbers(**weights_field, p + "/weights"));
    KINEMA_GET(knots_field, field(j, p, "knots"));
    KINEMA_GET(knots, numbers(**knots_field, p + "/knots"));
    if (*degree != std::floor(*degree) || *degree < 1 || *degree > 7)
      return fail(p + "/degree", "the degree is a whole number in [1, 7]");
    built = path::Curve::nurbs(static_cast<int>(*degree), std::move(*control), std::move(*weights),
                               std::move(*knots));
  } else if (*type == "arc" || *type == "helix") {
    const bool helix = *type == "helix";
    if (auto e =
            helix ? only(j, p, {"type", "centre", "radius", "x_axis", "y_axis", "pitch", "angle"})
                  : only(j, p, {"type", "centre", "radius", "x_axis", "y_axis", "angle"}))
      return *e;
    std::array<Vec3, 3> v;
    const std::array<const char*, 3> names{"centre", "x_axis", "y_axis"};
    for (std::size_t i = 0; i < 3; ++i) {
      KINEMA_GET(f, field(j, p, names[i]));
      KINEMA_GET(x, vec3(**f, p + "/" + names[i]));
      v[i] = *x;
    }
    std::array<double, 3> scalar{0.0, 0.0, 0.0};  // radius, angle, pitch
    const std::array<const char*, 3> scalar_names{"radius", "angle", "pitch"};
    for (std::size_t i = 0; i < (helix ? 3u : 2u); ++i) {
      KINEMA_GET(f, field(j, p, scalar_names[i]));
      KINEMA_GET(x, number(**f, p + "/" + scalar_names[i]));
      scalar[i] = *x;
    }
    built = helix ? path::Curve::helix(v[0], scalar[0], v[1], v[2], scalar[2], scalar[1])
                  : path::Curve::arc(v[0], scalar[0], v[1], v[2], scalar[1]);
  } else {
    return fail(p + "/type", fmt::format("unknown curve type '{}'; use polyline, bezier, "
                                         "catmull_rom, hermite, bspline, nurbs, arc or helix",
                                         *type));
  }
  if (!built) return fail(p, built.error().message);
  return built;
}

core::Result<PathSpec> PathReader::spec(const json& j) const {
  if (!j.is_object())
    return fail("", fmt::format("a path is a JSON object, found {}", describe(j)));
  if (auto e = only(j, "", {"$schema", "format", "version", "curve", "frames", "banking", "speed"}))
    return *e;
  if (j.contains("format")) {
    KINEMA_GET(f, string(j["format"], "/format"));
    if (*f != "kinema-path")
      return fail("/format", fmt::format("this is a '{}' file, not a kinema-path", *f));
  }
  if (j.contains("version")) {
    KINEMA_GET(v, number(j["version"], "/version"));
    if (*v != 1)
      return fail(
          "/version",
          fmt::format("format version {} is not supported (this kinema reads version 1)", *v));
  }
  KINEMA_GET(curve_field, field(j, "", "curve"));
  KINEMA_GET(c, curve(**curve_field, "/curve"));
  auto table = path::ArcLength::build(*c);
  if (!table) return fail("/curve", table.error().message);
  PathSpec spec{.path = std::move(*table)};
  if (j.contains("frames")) KINEMA_TRY(frames(j["frames"], spec));
  if (j.contains("banking")) {
    KINEMA_GET(options, banking(j["banking"]));
    spec.banking = *options;
  }
  if (j.contains("speed")) KINEMA_TRY(speed(j["speed"], spec));
  return spec;
}

// The centre of interest of a "coi" frames object `f` (at pointer p).
core::Result<path::CoiTarget> PathReader::coi(const json& f, const std::string& p) const {
  KINEMA_GET(coi_field, field(f, p, "coi"));
  const json& coi = **coi_field;
  const std::string q = p + "/coi";
  if (!coi.is_object()) return fail(q, "coi is an object");
  KINEMA_GET(mode_field, field(coi, q, "mode"));
  KINEMA_GET(mode, string(**mode_field, q + "/mode"));
  if (*mode == "object") {
    if (auto e = only(coi, q, {"mode", "track"})) return *e;
    KINEMA_GET(track_field, field(coi, q, "track"));
    KINEMA_GET(track, keyed_track(**track_field, q + "/track", curve::TrackType::kVec3));
    return path::CoiTarget{path::CoiObject{std::move(*track)}};
  } else if (*mode == "fixed") {
    if (auto e = only(coi, q, {"mode", "point"})) return *e;
    KINEMA_GET(pf, field(coi, q, "point"));
    KINEMA_GET(point, vec3(**pf, q + "/point"));
    return path::CoiTarget{path::CoiFixed{*point}};
  } else if (*mode == "look_ahead") {
    if (auto e = only(coi, q, {"mode", "distance"})) return *e;
    KINEMA_GET(df, field(coi, q, "distance"));
    KINEMA_GET(d, number(**df, q + "/distance"));
    return path::CoiTarget{path::CoiLookAhead{*d}};
  } else if (*mode == "barycentre") {
    if (auto e = only(coi, q, {"mode", "count", "spacing"})) return *e;
    path::CoiBarycentre b;
    if (coi.contains("count")) {
      KINEMA_GET(n, number(coi["count"], q + "/count"));
      if (!(*n >= 1 && *n <= 10000) || *n != std::floor(*n))
        return fail(q + "/count", "the count is a whole number in [1, 10000]");
      b.count = static_cast<std::size_t>(*n);
    }
    if (coi.contains("spacing")) {
      KINEMA_GET(x, number(coi["spacing"], q + "/spacing"));
      b.spacing = *x;
    }
    return path::CoiTarget{b};
  } else if (*mode == "curves") {
    if (auto e = only(coi, q, {"mode", "coi", "up"})) return *e;
    KINEMA_GET(cf, field(coi, q, "coi"));
    KINEMA_GET(coi_curve, curve(**cf, q + "/coi"));
    auto coi_table = path::ArcLength::build(*coi_curve);
    if (!coi_table) return fail(q + "/coi", coi_table.error().message);
    path::CoiCurves curves{std::move(*coi_table)};
    if (coi.contains("up")) {
      KINEMA_GET(up_curve, curve(coi["up"], q + "/up"));
      auto up_table = path::ArcLength::build(*up_curve);
      if (!up_table) return fail(q + "/up", up_table.error().message);
      curves.up = std::move(*up_table);
    }
    return path::CoiTarget{std::move(curves)};
  } else if (*mode == "sequence") {
    if (auto e = only(coi, q, {"mode", "points", "switch_times", "transition"})) return *e;
    path::CoiSequence seq;
    KINEMA_GET(pf, field(coi, q, "points"));
    KINEMA_GET(list, points(**pf, q + "/points"));
    seq.points = std::move(*list);
    if (coi.contains("switch_times")) {
      KINEMA_GET(t, numbers(coi["switch_times"], q + "/switch_times"));
      seq.switch_times = std::move(*t);
    }
    if (coi.contains("transition")) {
      KINEMA_GET(x, number(coi["transition"], q + "/transition"));
      seq.transition_s = *x;
    }
    return path::CoiTarget{std::move(seq)};
  } else {
    return fail(
        q + "/mode",
        fmt::format("unknown COI mode '{}'; use fixed, object, look_ahead, barycentre, curves or "
                    "sequence",
                    *mode));
  }
}

// The "frames" object: the method and its options.
core::Result<void> PathReader::frames(const json& f, PathSpec& spec) const {
  const std::string p = "/frames";
  if (!f.is_object()) return fail(p, "frames is an object");
  KINEMA_GET(method_field, field(f, p, "method"));
  KINEMA_GET(method_name, string(**method_field, p + "/method"));
  const auto method = parse_frame_method(*method_name);
  if (!method) {
    return fail(p + "/method",
                fmt::format("unknown frame method '{}'; use frenet, rmf or coi", *method_name));
  }
  spec.method = *method;
  if (*method == FrameMethod::kFrenet) {
    if (auto e = only(f, p, {"method", "straight_curvature", "jump_angle"})) return *e;
    for (auto [name, slot] : {std::pair{"straight_curvature", &spec.frenet.straight_curvature},
                              std::pair{"jump_angle", &spec.frenet.jump_angle}}) {
      if (!f.contains(name)) continue;
      KINEMA_GET(x, number(f[name], p + "/" + name));
      *slot = *x;
    }
  } else if (*method == FrameMethod::kRmf) {
    if (auto e = only(f, p, {"method", "initial_up", "close_twist"})) return *e;
    if (f.contains("initial_up")) {
      KINEMA_GET(up, vec3(f["initial_up"], p + "/initial_up"));
      spec.rmf.initial_up = *up;
    }
    if (f.contains("close_twist")) {
      KINEMA_GET(b, boolean(f["close_twist"], p + "/close_twist"));
      spec.rmf.close_twist = *b;
    }
  } else {
    if (auto e = only(f, p, {"method", "coi", "up", "tilt", "max_angular_speed", "focal_length"}))
      return *e;
    if (f.contains("focal_length")) {
      KINEMA_GET(track,
                 keyed_track(f["focal_length"], p + "/focal_length", curve::TrackType::kScalar));
      spec.camera.focal_length_m = std::move(*track);
    }
    if (f.contains("up")) {
      KINEMA_GET(up, vec3(f["up"], p + "/up"));
      spec.camera.up = *up;
    }
    for (auto [name, slot] :
         {std::pair{"tilt", &spec.camera.tilt_rad},
          std::pair{"max_angular_speed", &spec.camera.max_angular_speed_rad_s}}) {
      if (!f.contains(name)) continue;
      KINEMA_GET(x, number(f[name], p + "/" + name));
      *slot = *x;
    }
    KINEMA_GET(target, coi(f, p));
    spec.camera.target = std::move(*target);
  }
  return core::ok();
}

// The "banking" object.
core::Result<path::BankingOptions> PathReader::banking(const json& b) const {
  if (!b.is_object()) return fail("/banking", "banking is an object");
  if (auto e = only(b, "/banking", {"gain", "limit", "smoothing", "gravity"})) return *e;
  path::BankingOptions options;
  for (auto [name, slot] :
       {std::pair{"gain", &options.gain}, std::pair{"limit", &options.limit_rad},
        std::pair{"smoothing", &options.smoothing}, std::pair{"gravity", &options.gravity}}) {
    if (!b.contains(name)) continue;
    KINEMA_GET(x, number(b[name], std::string("/banking/") + name));
    *slot = *x;
  }
  if (auto v = options.validate(); !v) return fail("/banking", v.error().message);
  return options;
}

// The "speed" object: the profile and the duration it spans.
core::Result<void> PathReader::speed(const json& s, PathSpec& spec) const {
  if (!s.is_object()) return fail("/speed", "speed is an object");
  if (auto e = only(s, "/speed",
                    {"profile", "duration", "accelerate", "decelerate", "track", "fraction"}))
    return *e;
  std::string profile = "constant";
  if (s.contains("profile")) {
    KINEMA_GET(x, string(s["profile"], "/speed/profile"));
    profile = *x;
  }
  double duration = 1.0, accelerate = 0.25, decelerate = 0.25;
  for (auto [name, slot] : {std::pair{"duration", &duration}, std::pair{"accelerate", &accelerate},
                            std::pair{"decelerate", &decelerate}}) {
    if (!s.contains(name)) continue;
    KINEMA_GET(x, number(s[name], std::string("/speed/") + name));
    *slot = *x;
  }
  if (profile == "constant")
    spec.speed = path::ConstantSpeed{duration};
  else if (profile == "sine")
    spec.speed = path::SineEaseInOut{duration};
  else if (profile == "ramps")
    spec.speed = path::ConstantAccelerationRamps{duration, accelerate, decelerate};
  else if (profile == "keyed") {
    KINEMA_GET(track_field, field(s, "/speed", "track"));
    KINEMA_GET(track, keyed_track(**track_field, "/speed/track", curve::TrackType::kScalar));
    bool fraction = true;
    if (s.contains("fraction")) {
      if (!s["fraction"].is_boolean()) return fail("/speed/fraction", "fraction is true or false");
      fraction = s["fraction"].get<bool>();
    }
    if (!s.contains("duration")) duration = track->back_time();
    spec.speed = path::KeyedDistance{std::move(*track), fraction};
  } else {
    return fail(
        "/speed/profile",
        fmt::format("unknown speed profile '{}'; use constant, sine, ramps or keyed", profile));
  }
  if (auto v = path::validate(spec.speed); !v) return fail("/speed", v.error().message);
  spec.duration = duration;
  return core::ok();
}

#undef KINEMA_GET

}  // namespace

core::Result<PathSpec> parse_path_json(std::string_view text, std::string_view file) {
  auto document = detail::parse_json_document(text, file);
  if (!document) return document.error();
  return PathReader(text, file).spec(*document);
}

core::Result<PathSpec> read_path_json(const std::filesystem::path& file) {
  auto text = core::read_file(file);
  if (!text) return text.error();
  return parse_path_json(*text, file.string());
}

core::Result<std::vector<path::PathFrame>> sample_frames(const PathSpec& spec, std::size_t n) {
  if (n < 2) return core::invalid_argument("at least 2 samples");
  std::vector<double> times(n), s(n), speeds(n);
  const double length = spec.path.total();
  for (std::size_t i = 0; i < n; ++i) {
    times[i] = spec.duration * static_cast<double>(i) / static_cast<double>(n - 1);
    s[i] = path::distance_at(spec.speed, times[i], length);
  }
  const double h = 1e-4 * spec.duration;
  for (std::size_t i = 0; i < n; ++i) {
    speeds[i] = (path::distance_at(spec.speed, times[i] + h, length) -
                 path::distance_at(spec.speed, times[i] - h, length)) /
                (2 * h);
  }
  std::vector<path::PathFrame> frames;
  switch (spec.method) {
    case FrameMethod::kFrenet:
      frames = path::frenet_frames(spec.path, s, spec.frenet);
      break;
    case FrameMethod::kRmf:
      frames = path::rotation_minimising_frames(spec.path, s, spec.rmf);
      break;
    case FrameMethod::kCoi: {
      auto cameras = path::camera_frames(spec.path, times, spec.speed, spec.camera);
      if (!cameras) return cameras.error();
      for (const path::CameraFrame& c : *cameras) frames.push_back(c.frame);
      break;
    }
  }
  if (spec.banking) path::bank_frames(spec.path, frames, speeds, *spec.banking);
  return frames;
}

std::string_view to_string(FrameMethod method) noexcept {
  switch (method) {
    case FrameMethod::kFrenet:
      return "frenet";
    case FrameMethod::kRmf:
      return "rmf";
    case FrameMethod::kCoi:
      return "coi";
  }
  return "?";
}

core::Result<FrameMethod> parse_frame_method(std::string_view name) {
  for (const FrameMethod m : {FrameMethod::kFrenet, FrameMethod::kRmf, FrameMethod::kCoi}) {
    if (to_string(m) == name) return m;
  }
  return core::parse_error(
      fmt::format("unknown frame method '{}'; use one of frenet, rmf, coi", name));
}

std::vector<std::string_view> frame_flag_names(std::uint32_t flags) {
  static constexpr std::array<std::pair<std::uint32_t, std::string_view>, 7> kNames{{
      {path::kFrameStraight, "straight"},
      {path::kFrameCurvatureJump, "curvature_jump"},
      {path::kFrameFlip, "flip"},
      {path::kFrameNoTangent, "no_tangent"},
      {path::kFrameViewAlongUp, "view_along_up"},
      {path::kFrameCoiAtCamera, "coi_at_camera"},
      {path::kFrameSpeedLimited, "speed_limited"},
  }};
  std::vector<std::string_view> out;
  for (const auto& [bit, name] : kNames) {
    if ((flags & bit) != 0) out.push_back(name);
  }
  return out;
}

}  // namespace kinema::io
