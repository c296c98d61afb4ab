#include "kinema/io/clip_json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>

#include <nlohmann/json.hpp>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/json_location.hpp"

namespace kinema::io {
namespace {

using curve::TrackType;
using nlohmann::json;

constexpr std::string_view kFormatName = "kinema-clip";
constexpr int kFormatVersion = 1;

// The clip format's reader: value shapes per track type, keys, tracks and the clip.
class Reader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  // A value of `type`: a number, an array of numbers, or (points) an array of [x, y, z].
  [[nodiscard]] core::Result<std::vector<double>> value(const json& j, const std::string& pointer,
                                                        TrackType type) const {
    std::vector<double> out;
    if (type == TrackType::kScalar) {
      auto v = number(j, pointer);
      if (!v) return v.error();
      out.push_back(*v);
      return out;
    }
    if (!j.is_array())
      return fail(pointer, fmt::format("a {} value is an array, found {}", curve::to_string(type),
                                       describe(j)));
    if (type == TrackType::kPoints) {
      for (std::size_t i = 0; i < j.size(); ++i) {
        const std::string p = fmt::format("{}/{}", pointer, i);
        if (!j[i].is_array() || j[i].size() != 3)
          return fail(p, "a point is an array of 3 numbers [x, y, z]");
        for (std::size_t c = 0; c < 3; ++c) {
          auto v = number(j[i][c], fmt::format("{}/{}", p, c));
          if (!v) return v.error();
          out.push_back(*v);
        }
      }
      if (out.empty()) return fail(pointer, "a point array needs at least one point");
      return out;
    }
    const std::size_t width = curve::fixed_width(type);
    if (width != 0 && j.size() != width) {
      return fail(pointer, fmt::format("a {} value has {} numbers, found {}",
                                       curve::to_string(type), width, j.size()));
    }
    if (type == TrackType::kColor && j.size() != 3 && j.size() != 4) {
      return fail(pointer,
                  fmt::format("a colour has 3 (RGB) or 4 (RGBA) numbers, found {}", j.size()));
    }
    for (std::size_t i = 0; i < j.size(); ++i) {
      auto v = number(j[i], fmt::format("{}/{}", pointer, i));
      if (!v) return v.error();
      out.push_back(*v);
    }
    return out;
  }

  [[nodiscard]] core::Result<curve::TrackKey> key(const json& j, const std::string& pointer,
                                                  TrackType type) const;
  [[nodiscard]] core::Result<curve::TrackDesc> track(const json& j,
                                                     const std::string& pointer) const;
  [[nodiscard]] core::Result<curve::ClipDesc> clip(const json& j) const;
};

core::Result<curve::TrackKey> Reader::key(const json& j, const std::string& pointer,
                                          TrackType type) const {
  if (!j.is_object())
    return fail(pointer, fmt::format("a key is an object, found {}", describe(j)));
  if (auto e = only(j, pointer,
                    {"t", "value", "interpolation", "easing", "handle_left_type",
                     "handle_right_type", "handle_left", "handle_right", "back", "amplitude",
                     "period", "tension", "continuity", "bias", "tangent_in", "tangent_out"})) {
    return *e;
  }
  curve::TrackKey k;
  if (!j.contains("t")) return fail(pointer, "a key needs its time \"t\" (seconds)");
  if (!j.contains("value")) return fail(pointer, "a key needs its \"value\"");
  auto t = number(j["t"], pointer + "/t");
  if (!t) return t.error();
  k.time = *t;
  auto v = value(j["value"], pointer + "/value", type);
  if (!v) return v.error();
  k.value = std::move(*v);
  // Rotation tracks default to the smooth rotation spline; everything else to Blender's Bézier.
  k.interpolation = curve::Interpolation::kBezier;
  if (j.contains("interpolation")) {
    auto i = enumeration<curve::Interpolation>(j["interpolation"], pointer + "/interpolation",
                                               curve::parse_interpolation);
    if (!i) return i.error();
    k.interpolation = *i;
  }
  if (j.contains("easing")) {
    auto e =
        enumeration<curve::EasingMode>(j["easing"], pointer + "/easing", curve::parse_easing_mode);
    if (!e) return e.error();
    k.easing = *e;
  }
  for (auto [field, slot] : {std::pair{"handle_left_type", &k.left_type},
                             std::pair{"handle_right_type", &k.right_type}}) {
    if (!j.contains(field)) continue;
    auto h =
        enumeration<curve::HandleType>(j[field], pointer + "/" + field, curve::parse_handle_type);
    if (!h) return h.error();
    *slot = *h;
  }
  for (auto [field, time, values] :
       {std::tuple{"handle_left", &k.left_handle_time, &k.left_handle_value},
        std::tuple{"handle_right", &k.right_handle_time, &k.right_handle_value}}) {
    if (!j.contains(field)) continue;
    const json& h = j[field];
    const std::string p = pointer + "/" + field;
    if (!h.is_array() || h.size() != 2) return fail(p, "a handle is [time, value]");
    auto ht = number(h[0], p + "/0");
    if (!ht) return ht.error();
    auto hv = value(h[1], p + "/1", type);
    if (!hv) return hv.error();
    if (hv->size() != k.value.size()) {
      return fail(p + "/1", fmt::format("the handle has {} numbers but the value {}", hv->size(),
                                        k.value.size()));
    }
    *time = *ht;
    *values = std::move(*hv);
  }
  for (auto [field, slot] :
       {std::pair{"back", &k.easing_parameters.back},
        std::pair{"amplitude", &k.easing_parameters.amplitude},
        std::pair{"period", &k.easing_parameters.period}, std::pair{"tension", &k.tension},
        std::pair{"continuity", &k.continuity}, std::pair{"bias", &k.bias}}) {
    if (!j.contains(field)) continue;
    auto x = number(j[field], pointer + "/" + field);
    if (!x) return x.error();
    *slot = *x;
  }
  for (auto [field, slot] :
       {std::pair{"tangent_in", &k.tangent_in}, std::pair{"tangent_out", &k.tangent_out}}) {
    if (!j.contains(field)) continue;
    auto x = value(j[field], pointer + "/" + field, type);
    if (!x) return x.error();
    if (x->size() != k.value.size()) {
      return fail(pointer + "/" + field, fmt::format("the tangent has {} numbers but the value {}",
                                                     x->size(), k.value.size()));
    }
    *slot = std::move(*x);
  }
  return k;
}

core::Result<curve::TrackDesc> Reader::track(const json& j, const std::string& pointer) const {
  if (!j.is_object())
    return fail(pointer, fmt::format("a track is an object, found {}", describe(j)));
  if (auto e =
          only(j, pointer, {"name", "type", "extrapolation", "auto_smoothing", "color", "keys"}))
    return *e;
  curve::TrackDesc d;
  if (!j.contains("name"))
    return fail(pointer, "a track needs its target path \"name\" (e.g. \"LeftArm.rotation\")");
  auto name = string(j["name"], pointer + "/name");
  if (!name) return name.error();
  if (name->empty()) return fail(pointer + "/name", "the target path is empty");
  d.name = std::move(*name);
  if (j.contains("type")) {
    auto t = enumeration<TrackType>(j["type"], pointer + "/type", curve::parse_track_type);
    if (!t) return t.error();
    d.type = *t;
  }
  if (j.contains("extrapolation")) {
    auto e = enumeration<curve::Extrapolation>(j["extrapolation"], pointer + "/extrapolation",
                                               curve::parse_extrapolation);
    if (!e) return e.error();
    d.extrapolation = *e;
  }
  if (j.contains("auto_smoothing")) {
    const std::string p = pointer + "/auto_smoothing";
    auto e = enumeration<curve::AutoSmoothing>(j["auto_smoothing"], p, curve::parse_auto_smoothing);
    if (!e) return e.error();
    if (*e != curve::AutoSmoothing::kNone &&
        (d.type == TrackType::kNormal || d.type == TrackType::kQuaternion)) {
      return fail(p, fmt::format("a {} track interpolates on the sphere without Bézier handles; "
                                 "auto_smoothing applies to the other types",
                                 curve::to_string(d.type)));
    }
    d.auto_smoothing = *e;
  }
  if (j.contains("color")) {
    const std::string p = pointer + "/color";
    if (d.type != TrackType::kColor)
      return fail(p, "colour options apply to tracks of type \"color\" only");
    const json& c = j["color"];
    if (!c.is_object()) return fail(p, "colour options are an object");
    if (auto e = only(c, p,
                      {"key_encoding", "output_encoding", "interpolate_encoded", "clamp_to_gamut"}))
      return *e;
    for (auto [field, slot] : {std::pair{"key_encoding", &d.color.key_encoding},
                               std::pair{"output_encoding", &d.color.output_encoding}}) {
      if (!c.contains(field)) continue;
      auto e =
          enumeration<curve::ColorEncoding>(c[field], p + "/" + field, curve::parse_color_encoding);
      if (!e) return e.error();
      *slot = *e;
    }
    for (auto [field, slot] : {std::pair{"interpolate_encoded", &d.color.interpolate_encoded},
                               std::pair{"clamp_to_gamut", &d.color.clamp_to_gamut}}) {
      if (!c.contains(field)) continue;
      auto b = boolean(c[field], p + "/" + field);
      if (!b) return b.error();
      *slot = *b;
    }
  }
  if (!j.contains("keys")) return fail(pointer, "a track needs its \"keys\"");
  const json& keys = j["keys"];
  if (!keys.is_array() || keys.empty())
    return fail(pointer + "/keys", "\"keys\" is a non-empty array of key objects");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string p = fmt::format("{}/keys/{}", pointer, i);
    auto k = key(keys[i], p, d.type);
    if (!k) return k.error();
    if (!d.keys.empty() && !(k->time > d.keys.back().time)) {
      return fail(
          p + "/t",
          fmt::format("time {} does not come after the previous key's {}; keys are in time order",
                      k->time, d.keys.back().time));
    }
    if (!d.keys.empty() && k->value.size() != d.keys.front().value.size()) {
      return fail(p + "/value", fmt::format("this value has {} numbers but the first key's has {}",
                                            k->value.size(), d.keys.front().value.size()));
    }
    d.keys.push_back(std::move(*k));
  }
  return d;
}

core::Result<curve::ClipDesc> Reader::clip(const json& j) const {
  if (!j.is_object())
    return fail("", fmt::format("a clip is a JSON object, found {}", describe(j)));
  if (auto e =
          only(j, "", {"$schema", "format", "version", "name", "duration", "frame_rate", "tracks"}))
    return *e;
  if (j.contains("format")) {
    auto f = string(j["format"], "/format");
    if (!f) return f.error();
    if (*f != kFormatName)
      return fail("/format", fmt::format("this is a '{}' file, not a {}", *f, kFormatName));
  }
  if (j.contains("version")) {
    auto v = number(j["version"], "/version");
    if (!v) return v.error();
    if (*v != kFormatVersion) {
      return fail("/version",
                  fmt::format("format version {} is not supported (this kinema reads version {})",
                              *v, kFormatVersion));
    }
  }
  curve::ClipDesc d;
  if (j.contains("name")) {
    auto n = string(j["name"], "/name");
    if (!n) return n.error();
    d.name = std::move(*n);
  }
  for (auto [field, slot] :
       {std::pair{"duration", &d.duration}, std::pair{"frame_rate", &d.frame_rate}}) {
    if (!j.contains(field)) continue;
    auto x = number(j[field], std::string("/") + field);
    if (!x) return x.error();
    *slot = *x;
  }
  if (d.duration < 0.0) return fail("/duration", "the duration is negative");
  if (!(d.frame_rate > 0.0)) return fail("/frame_rate", "the frame rate must be positive");
  if (!j.contains("tracks")) return fail("", "a clip needs its \"tracks\" array");
  const json& tracks = j["tracks"];
  if (!tracks.is_array())
    return fail("/tracks", fmt::format("\"tracks\" is an array, found {}", describe(tracks)));
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const std::string p = fmt::format("/tracks/{}", i);
    auto t = track(tracks[i], p);
    if (!t) return t.error();
    for (std::size_t other = 0; other < d.tracks.size(); ++other) {
      if (d.tracks[other].name == t->name) {
        return fail(p + "/name",
                    fmt::format("target '{}' is already driven by track {}", t->name, other));
      }
    }
    d.tracks.push_back(std::move(*t));
  }
  return d;
}

json value_json(TrackType type, std::span<const double> v) {
  if (type == TrackType::kScalar) return v[0];
  json a = json::array();
  if (type == TrackType::kPoints) {
    for (std::size_t i = 0; i + 2 < v.size(); i += 3)
      a.push_back(json::array({v[i], v[i + 1], v[i + 2]}));
    return a;
  }
  for (double x : v) a.push_back(x);
  return a;
}

bool computed(curve::HandleType h) {
  return h != curve::HandleType::kFree && h != curve::HandleType::kAligned;
}

}  // namespace

core::Result<curve::ClipDesc> parse_clip_json(std::string_view text, std::string_view file) {
  auto document = detail::parse_json_document(text, file);
  if (!document) return document.error();
  return Reader(text, file).clip(*document);
}

core::Result<curve::Clip> build_clip_json(std::string_view text, std::string_view file) {
  auto desc = parse_clip_json(text, file);
  if (!desc) return desc.error();
  auto clip = curve::Clip::build(std::move(*desc));
  if (clip) return clip;
  // Error path only: parse again and build the tracks one by one, so that a track's failure is
  // located at its track (the success path builds each track once).
  const auto again = parse_clip_json(text, file);
  for (std::size_t i = 0; again && i < again->tracks.size(); ++i) {
    auto track = curve::Track::build(again->tracks[i]);
    if (!track) {
      const std::string pointer = fmt::format("/tracks/{}", i);
      return core::parse_error(fmt::format("{}: {}", pointer, track.error().message),
                               locate_json_pointer(text, pointer, file));
    }
  }
  core::Error e = clip.error();
  e.location = location_of_offset(text, 0, file);
  return e;
}

core::Result<curve::Clip> read_clip_json(const std::filesystem::path& path) {
  auto text = core::read_file(path);
  if (!text) return text.error();
  return build_clip_json(*text, path.string());
}

std::string format_value(TrackType type, std::span<const double> value) {
  return value_json(type, value).dump();
}

std::string format_sample(const curve::Clip& clip, double t, std::span<const double> values) {
  std::string out = fmt::format("{{\"t\": {}, \"values\": {{", json(t).dump());
  bool first = true;
  for (const curve::PropertySlot& slot : clip.layout().slots()) {
    out += fmt::format("{}{}: {}", first ? "" : ", ", json(slot.target).dump(),
                       value_json(slot.type, values.subspan(slot.offset, slot.width)).dump());
    first = false;
  }
  out += "}}";
  return out;
}

std::string format_clip_json(const curve::ClipDesc& clip) {
  const curve::Key default_key{};
  std::string out = "{\n";
  out += fmt::format("  \"format\": \"{}\",\n  \"version\": {},\n", kFormatName, kFormatVersion);
  if (!clip.name.empty()) out += fmt::format("  \"name\": {},\n", json(clip.name).dump());
  if (clip.duration > 0.0) out += fmt::format("  \"duration\": {},\n", json(clip.duration).dump());
  out += fmt::format("  \"frame_rate\": {},\n  \"tracks\": [", json(clip.frame_rate).dump());
  for (std::size_t ti = 0; ti < clip.tracks.size(); ++ti) {
    const curve::TrackDesc& t = clip.tracks[ti];
    nlohmann::ordered_json head;
    head["name"] = t.name;
    head["type"] = curve::to_string(t.type);
    if (t.extrapolation != curve::Extrapolation::kConstant)
      head["extrapolation"] = curve::to_string(t.extrapolation);
    if (t.auto_smoothing != curve::AutoSmoothing::kNone)
      head["auto_smoothing"] = curve::to_string(t.auto_smoothing);
    if (t.type == TrackType::kColor) {
      const curve::ColorOptions defaults{};
      nlohmann::ordered_json c = nlohmann::ordered_json::object();
      if (t.color.key_encoding != defaults.key_encoding)
        c["key_encoding"] = curve::to_string(t.color.key_encoding);
      if (t.color.output_encoding != defaults.output_encoding)
        c["output_encoding"] = curve::to_string(t.color.output_encoding);
      if (t.color.interpolate_encoded != defaults.interpolate_encoded)
        c["interpolate_encoded"] = t.color.interpolate_encoded;
      if (t.color.clamp_to_gamut != defaults.clamp_to_gamut)
        c["clamp_to_gamut"] = t.color.clamp_to_gamut;
      if (!c.empty()) head["color"] = c;
    }
    std::string head_text = head.dump();
    head_text.pop_back();  // reopen the object for the keys
    out += fmt::format("{}\n    {}, \"keys\": [", ti > 0 ? "," : "", head_text);
    for (std::size_t ki = 0; ki < t.keys.size(); ++ki) {
      const curve::TrackKey& k = t.keys[ki];
      nlohmann::ordered_json o;
      o["t"] = k.time;
      o["value"] = value_json(t.type, k.value);
      o["interpolation"] = curve::to_string(k.interpolation);
      if (k.easing != curve::EasingMode::kAuto) o["easing"] = curve::to_string(k.easing);
      if (k.left_type != default_key.left_type)
        o["handle_left_type"] = curve::to_string(k.left_type);
      if (k.right_type != default_key.right_type)
        o["handle_right_type"] = curve::to_string(k.right_type);
      if (!computed(k.left_type) && !k.left_handle_value.empty()) {
        o["handle_left"] = {k.left_handle_time, value_json(t.type, k.left_handle_value)};
      }
      if (!computed(k.right_type) && !k.right_handle_value.empty()) {
        o["handle_right"] = {k.right_handle_time, value_json(t.type, k.right_handle_value)};
      }
      const curve::EasingParameters p{};
      if (k.easing_parameters.back != p.back) o["back"] = k.easing_parameters.back;
      if (k.easing_parameters.amplitude != p.amplitude)
        o["amplitude"] = k.easing_parameters.amplitude;
      if (k.easing_parameters.period != p.period) o["period"] = k.easing_parameters.period;
      if (k.tension != 0.0) o["tension"] = k.tension;
      if (k.continuity != 0.0) o["continuity"] = k.continuity;
      if (k.bias != 0.0) o["bias"] = k.bias;
      if (!k.tangent_in.empty()) o["tangent_in"] = value_json(t.type, k.tangent_in);
      if (!k.tangent_out.empty()) o["tangent_out"] = value_json(t.type, k.tangent_out);
      out += fmt::format("{}\n      {}", ki > 0 ? "," : "", o.dump());
    }
    out += "\n    ]}";
  }
  out += "\n  ]\n}\n";
  return out;
}

core::Result<void> write_clip_json(const std::filesystem::path& path, const curve::ClipDesc& clip) {
  return core::write_file_atomic(path, format_clip_json(clip));
}

}  // namespace kinema::io
