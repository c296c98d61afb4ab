#include "kinema/io/take.hpp"

#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::json;

class TakeReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<double> positive(const json& j, const std::string& p) const {
    KINEMA_GET(v, number(j, p));
    if (!(*v > 0.0)) return fail(p, "the value must be positive");
    return *v;
  }

  core::Result<int> count(const json& j, const std::string& p, int least) const {
    if (!j.is_number_integer() || j.get<std::int64_t>() < least ||
        j.get<std::int64_t>() > 100'000'000)
      return fail(p, fmt::format("expected a whole number ≥ {}, found {}", least, describe(j)));
    return static_cast<int>(j.get<std::int64_t>());
  }

  core::Result<TakeManifest> document(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("a take manifest is an object, found {}", describe(j)));
    if (auto e = only(
            j, "",
            {"format", "version", "motion", "frame_rate", "frames", "first_frame", "marker_set",
             "marker_diameter_m", "noise_px", "seed", "images", "cameras", "wand", "lframe"}))
      return *e;
    for (const char* key :
         {"format", "version", "frame_rate", "frames", "cameras", "wand", "lframe"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    KINEMA_GET(format, string(j["format"], "/format"));
    if (*format != "kinema-take")
      return fail("/format", fmt::format("expected \"kinema-take\", found \"{}\"", *format));
    if (!j["version"].is_number_integer() || j["version"].get<std::int64_t>() != 1)
      return fail("/version", "this kinema reads take manifests of version 1");
    TakeManifest m;
    if (j.contains("motion")) {
      KINEMA_GET(s, string(j["motion"], "/motion"));
      m.motion = *s;
    }
    KINEMA_GET(rate, positive(j["frame_rate"], "/frame_rate"));
    m.frame_rate = *rate;
    KINEMA_GET(frames, count(j["frames"], "/frames", 1));
    m.frames = *frames;
    if (j.contains("first_frame")) {
      KINEMA_GET(first, count(j["first_frame"], "/first_frame", 0));
      m.first_frame = *first;
    }
    if (j.contains("marker_set")) {
      KINEMA_GET(s, string(j["marker_set"], "/marker_set"));
      m.marker_set = *s;
    }
    if (j.contains("marker_diameter_m")) {
      KINEMA_GET(d, positive(j["marker_diameter_m"], "/marker_diameter_m"));
      m.marker_diameter_m = *d;
    }
    if (j.contains("noise_px")) {
      KINEMA_GET(n, number(j["noise_px"], "/noise_px"));
      if (*n < 0.0) return fail("/noise_px", "the noise must not be negative");
      m.noise_px = *n;
    }
    if (j.contains("seed")) {
      if (!j["seed"].is_number_unsigned())
        return fail("/seed",
                    fmt::format("expected a whole number ≥ 0, found {}", describe(j["seed"])));
      m.seed = j["seed"].get<std::uint64_t>();
    }
    if (j.contains("images")) {
      KINEMA_GET(b, boolean(j["images"], "/images"));
      m.images = *b;
    }
    const json& cameras = j["cameras"];
    if (!cameras.is_array() || cameras.empty())
      return fail("/cameras", fmt::format("expected a non-empty array of camera names, found {}",
                                          describe(cameras)));
    for (std::size_t i = 0; i < cameras.size(); ++i) {
      KINEMA_GET(s, string(cameras[i], fmt::format("/cameras/{}", i)));
      if (s->empty()) return fail(fmt::format("/cameras/{}", i), "a camera name must not be empty");
      m.cameras.push_back(*s);
    }
    const json& wand = j["wand"];
    if (!wand.is_object())
      return fail("/wand",
                  fmt::format("expected {{\"a\": …, \"b\": …}}, found {}", describe(wand)));
    if (auto e = only(wand, "/wand", {"a", "b"})) return *e;
    if (!wand.contains("a") || !wand.contains("b"))
      return fail("/wand", "the wand needs both spacings \"a\" and \"b\"");
    KINEMA_GET(a, positive(wand["a"], "/wand/a"));
    KINEMA_GET(b, positive(wand["b"], "/wand/b"));
    m.wand_a_m = *a;
    m.wand_b_m = *b;
    const json& lframe = j["lframe"];
    if (!lframe.is_array() || lframe.size() < 3)
      return fail("/lframe",
                  fmt::format("expected at least 3 [x, y, z] markers, found {}", describe(lframe)));
    for (std::size_t i = 0; i < lframe.size(); ++i) {
      KINEMA_GET(v, vec3(lframe[i], fmt::format("/lframe/{}", i)));
      m.lframe.push_back(*v);
    }
    return m;
  }
};

}  // namespace

core::Result<TakeManifest> parse_take_manifest(std::string_view text, std::string_view name) {
  KINEMA_GET(document, detail::parse_json_document(text, name));
  return TakeReader(text, name).document(*document);
}

core::Result<TakeManifest> read_take_manifest(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_take_manifest(*text, file.string());
}

core::Result<std::string> format_take_manifest(const TakeManifest& m) {
  const auto invalid = [](std::string s) {
    return core::make_error(ErrorCode::kInvalidArgument, std::move(s));
  };
  if (!(m.frame_rate > 0.0) || !std::isfinite(m.frame_rate))
    return invalid("the frame rate must be positive");
  if (m.frames < 1 || m.first_frame < 0)
    return invalid("a take has at least one frame, from frame 0 or later");
  if (!(m.wand_a_m > 0.0) || !(m.wand_b_m > 0.0) || !std::isfinite(m.wand_a_m) ||
      !std::isfinite(m.wand_b_m))
    return invalid("the wand spacings must be positive");
  if (m.cameras.empty()) return invalid("a take has at least one camera");
  if (m.lframe.size() < 3) return invalid("an L-frame has at least 3 markers");
  if (!(m.marker_diameter_m > 0.0) || !(m.noise_px >= 0.0) || !std::isfinite(m.noise_px))
    return invalid("the marker diameter must be positive and the noise finite and ≥ 0");
  nlohmann::ordered_json j;
  j["format"] = "kinema-take";
  j["version"] = 1;
  j["motion"] = m.motion;
  j["frame_rate"] = m.frame_rate;
  j["frames"] = m.frames;
  j["first_frame"] = m.first_frame;
  j["marker_set"] = m.marker_set;
  j["marker_diameter_m"] = m.marker_diameter_m;
  j["noise_px"] = m.noise_px;
  j["seed"] = m.seed;
  j["images"] = m.images;
  j["cameras"] = m.cameras;
  j["wand"] = {{"a", m.wand_a_m}, {"b", m.wand_b_m}};
  j["lframe"] = nlohmann::ordered_json::array();
  for (const auto& p : m.lframe) {
    if (!p.allFinite()) return invalid("an L-frame marker is not finite");
    j["lframe"].push_back({p.x(), p.y(), p.z()});
  }
  for (const auto& c : m.cameras)
    if (c.empty()) return invalid("a camera name is empty");
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

core::Result<void> write_take_manifest(const std::filesystem::path& file,
                                       const TakeManifest& manifest) {
  KINEMA_GET(text, format_take_manifest(manifest));
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
