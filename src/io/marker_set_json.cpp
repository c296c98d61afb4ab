#include "kinema/io/marker_set_json.hpp"

#include <set>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using detail::json;

class MarkerSetReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<skeleton::MarkerSet> document(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("a marker set is an object, found {}", describe(j)));
    if (auto e = only(j, "", {"name", "diameter_m", "markers"})) return *e;
    if (!j.contains("markers")) return fail("", "missing field \"markers\"");
    skeleton::MarkerSet set;
    if (j.contains("name")) {
      KINEMA_GET(n, string(j["name"], "/name"));
      set.name = *n;
    }
    if (j.contains("diameter_m")) {
      KINEMA_GET(d, number(j["diameter_m"], "/diameter_m"));
      if (!(*d > 0.0 && *d < 1.0))
        return fail("/diameter_m", "a marker diameter is between 0 and 1 m");
      set.diameter_m = *d;
    }
    const json& markers = j["markers"];
    if (!markers.is_array() || markers.empty())
      return fail("/markers", fmt::format("expected a non-empty array of markers, found {}",
                                          describe(markers)));
    std::set<std::string> seen;
    for (std::size_t i = 0; i < markers.size(); ++i) {
      const std::string p = fmt::format("/markers/{}", i);
      const json& m = markers[i];
      if (!m.is_object())
        return fail(p, fmt::format("a marker is an object, found {}", describe(m)));
      if (auto e = only(m, p, {"name", "ride", "anchor", "toward", "along", "offset"})) return *e;
      for (const char* key : {"name", "ride", "anchor", "offset"})
        if (!m.contains(key)) return fail(p, fmt::format("missing field \"{}\"", key));
      skeleton::MarkerDef def;
      KINEMA_GET(name, string(m["name"], p + "/name"));
      if (name->empty()) return fail(p + "/name", "a marker name must not be empty");
      if (!seen.insert(*name).second)
        return fail(p + "/name", fmt::format("the marker '{}' is listed twice", *name));
      def.name = *name;
      KINEMA_GET(ride, string(m["ride"], p + "/ride"));
      KINEMA_GET(anchor, string(m["anchor"], p + "/anchor"));
      if (ride->empty() || anchor->empty())
        return fail(p, "ride and anchor name a joint role or joint");
      def.ride = *ride;
      def.anchor = *anchor;
      if (m.contains("toward")) {
        KINEMA_GET(toward, string(m["toward"], p + "/toward"));
        def.toward = *toward;
      }
      if (m.contains("along")) {
        KINEMA_GET(along, number(m["along"], p + "/along"));
        if (*along < 0.0 || *along > 1.0)
          return fail(p + "/along", "along is a fraction of the way, 0 … 1");
        def.along = *along;
      }
      KINEMA_GET(offset, vec3(m["offset"], p + "/offset"));
      def.offset_in_body = *offset;
      set.markers.push_back(std::move(def));
    }
    return set;
  }
};

}  // namespace

core::Result<skeleton::MarkerSet> parse_marker_set_json(std::string_view text,
                                                        std::string_view name) {
  KINEMA_GET(document, detail::parse_json_document(text, name));
  return MarkerSetReader(text, name).document(*document);
}

core::Result<skeleton::MarkerSet> read_marker_set_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_marker_set_json(*text, file.string());
}

std::string format_marker_set_json(const skeleton::MarkerSet& set) {
  nlohmann::ordered_json j;
  j["name"] = set.name;
  j["diameter_m"] = set.diameter_m;
  j["markers"] = nlohmann::ordered_json::array();
  for (const auto& m : set.markers) {
    nlohmann::ordered_json o;
    o["name"] = m.name;
    o["ride"] = m.ride;
    o["anchor"] = m.anchor;
    if (!m.toward.empty()) {
      o["toward"] = m.toward;
      o["along"] = m.along;
    }
    o["offset"] = {m.offset_in_body.x(), m.offset_in_body.y(), m.offset_in_body.z()};
    j["markers"].push_back(o);
  }
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace kinema::io
