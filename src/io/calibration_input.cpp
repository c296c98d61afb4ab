#include "kinema/io/calibration_input.hpp"

#include "json_reader.hpp"

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using detail::json;

class CalibrationReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  // "camera", "width", "height" of either input.
  template <class Input>
  core::Result<void> header(const json& j, Input& out) const {
    for (const char* key : {"width", "height"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    KINEMA_GET(w, pixel_count(j["width"], "/width"));
    KINEMA_GET(h, pixel_count(j["height"], "/height"));
    out.width = *w;
    out.height = *h;
    if (j.contains("camera")) {
      KINEMA_GET(c, string(j["camera"], "/camera"));
      if (c->empty()) return fail("/camera", "the camera name must not be empty");
      out.camera = *c;
    }
    return core::ok();
  }

  core::Result<KnownPointsInput> known(const json& j) const {
    if (!j.is_object()) return fail("", fmt::format("expected an object, found {}", describe(j)));
    if (auto e = only(j, "", {"camera", "width", "height", "points"})) return *e;
    KnownPointsInput out;
    KINEMA_GET(h, header(j, out));
    if (!j.contains("points")) return fail("", "missing field \"points\"");
    const json& pts = j["points"];
    if (!pts.is_array())
      return fail("/points", fmt::format("expected an array of points, found {}", describe(pts)));
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const std::string p = fmt::format("/points/{}", i);
      const json& e = pts[i];
      if (!e.is_object())
        return fail(p,
                    fmt::format("a point is {{\"world\": [x, y, z], \"pixel\": [u, v]}}, found {}",
                                describe(e)));
      if (auto err = only(e, p, {"world", "pixel"})) return *err;
      if (!e.contains("world")) return fail(p, "missing field \"world\"");
      if (!e.contains("pixel")) return fail(p, "missing field \"pixel\"");
      KINEMA_GET(w, vec3(e["world"], p + "/world"));
      KINEMA_GET(px, vec2(e["pixel"], p + "/pixel"));
      out.world.push_back(*w);
      out.pixels.push_back(*px);
    }
    return out;
  }

  core::Result<PlanarViewsInput> planar(const json& j) const {
    if (!j.is_object()) return fail("", fmt::format("expected an object, found {}", describe(j)));
    if (auto e = only(j, "", {"camera", "width", "height", "board", "views"})) return *e;
    PlanarViewsInput out;
    KINEMA_GET(h, header(j, out));
    if (!j.contains("board")) return fail("", "missing field \"board\"");
    if (!j.contains("views")) return fail("", "missing field \"views\"");
    const json& board = j["board"];
    if (!board.is_object())
      return fail("/board", fmt::format("a board is an object, found {}", describe(board)));
    if (board.contains("points")) {
      if (auto e = only(board, "/board", {"points"})) return *e;
      const json& pts = board["points"];
      if (!pts.is_array())
        return fail("/board/points",
                    fmt::format("expected an array of [x, y, z], found {}", describe(pts)));
      for (std::size_t i = 0; i < pts.size(); ++i) {
        const std::string p = fmt::format("/board/points/{}", i);
        KINEMA_GET(v, vec3(pts[i], p));
        if (v->z() != 0.0) return fail(p + "/2", "board points lie in their plane: z must be 0");
        out.board.push_back(*v);
      }
      if (out.board.size() < 4) return fail("/board/points", "a board needs at least 4 points");
    } else {
      if (auto e = only(board, "/board", {"columns", "rows", "square"})) return *e;
      for (const char* key : {"columns", "rows", "square"})
        if (!board.contains(key))
          return fail("/board", fmt::format("missing field \"{}\" (or give \"points\")", key));
      const json& cols = board["columns"];
      const json& rows = board["rows"];
      if (!cols.is_number_integer() || cols.get<std::int64_t>() < 2 ||
          cols.get<std::int64_t>() > 1000)
        return fail("/board/columns", "columns must be a whole number from 2 to 1000");
      if (!rows.is_number_integer() || rows.get<std::int64_t>() < 2 ||
          rows.get<std::int64_t>() > 1000)
        return fail("/board/rows", "rows must be a whole number from 2 to 1000");
      KINEMA_GET(square, number(board["square"], "/board/square"));
      if (!(*square > 0.0))
        return fail("/board/square", "the square size must be positive (metres)");
      const auto c = cols.get<std::int64_t>();
      const auto r = rows.get<std::int64_t>();
      for (std::int64_t i = 0; i < c * r; ++i)
        out.board.emplace_back(static_cast<double>(i % c) * *square,
                               static_cast<double>(i / c) * *square, 0.0);
    }
    const json& views = j["views"];
    if (!views.is_array())
      return fail("/views", fmt::format("expected an array of views, found {}", describe(views)));
    for (std::size_t v = 0; v < views.size(); ++v) {
      const std::string p = fmt::format("/views/{}", v);
      const json& view = views[v];
      if (!view.is_object())
        return fail(p, fmt::format("a view is an object, found {}", describe(view)));
      if (auto e = only(view, p, {"name", "pixels"})) return *e;
      PlanarViewsInput::View out_view;
      out_view.name = fmt::format("view {}", v);
      if (view.contains("name")) {
        KINEMA_GET(n, string(view["name"], p + "/name"));
        out_view.name = *n;
      }
      if (!view.contains("pixels")) return fail(p, "missing field \"pixels\"");
      const json& px = view["pixels"];
      if (!px.is_array() || px.size() != out.board.size())
        return fail(p + "/pixels", fmt::format("expected {} pixels (one per board point), found {}",
                                               out.board.size(), describe(px)));
      for (std::size_t i = 0; i < px.size(); ++i) {
        KINEMA_GET(uv, vec2(px[i], fmt::format("{}/pixels/{}", p, i)));
        out_view.pixels.push_back(*uv);
      }
      out.views.push_back(std::move(out_view));
    }
    return out;
  }

  core::Result<LFrameInput> lframe(const json& j, std::string_view file) const {
    if (!j.is_object()) return fail("", fmt::format("expected an object, found {}", describe(j)));
    if (auto e = only(j, "", {"markers_in_world", "observations"})) return *e;
    for (const char* key : {"markers_in_world", "observations"})
      if (!j.contains(key)) return fail("", fmt::format("missing field \"{}\"", key));
    const json& m = j["markers_in_world"];
    if (!m.is_array() || m.size() < 3 || m.size() > 8)
      return fail("/markers_in_world",
                  fmt::format("an L-frame has 3 to 8 markers [x, y, z], found {}", describe(m)));
    LFrameInput out;
    for (std::size_t i = 0; i < m.size(); ++i) {
      KINEMA_GET(v, vec3(m[i], fmt::format("/markers_in_world/{}", i)));
      out.markers_in_world.push_back(*v);
    }
    KINEMA_GET(obs, string(j["observations"], "/observations"));
    if (obs->empty()) return fail("/observations", "the observation file name is empty");
    out.observations = std::filesystem::path(file).parent_path() / *obs;
    return out;
  }
};

}  // namespace

core::Result<LFrameInput> parse_lframe_json(std::string_view text, std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return CalibrationReader(text, name).lframe(*document, name);
}

core::Result<LFrameInput> read_lframe_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_lframe_json(*text, file.string());
}

core::Result<KnownPointsInput> parse_known_points_json(std::string_view text,
                                                       std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return CalibrationReader(text, name).known(*document);
}

core::Result<KnownPointsInput> read_known_points_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_known_points_json(*text, file.string());
}

core::Result<PlanarViewsInput> parse_planar_views_json(std::string_view text,
                                                       std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return CalibrationReader(text, name).planar(*document);
}

core::Result<PlanarViewsInput> read_planar_views_json(const std::filesystem::path& file) {
  KINEMA_GET(text, core::read_file(file));
  return parse_planar_views_json(*text, file.string());
}

core::Result<std::string> format_lframe_json(const LFrameInput& lframe) {
  if (lframe.markers_in_world.size() < 3 || lframe.markers_in_world.size() > 8)
    return core::invalid_argument("an L-frame has 3 to 8 markers");
  if (lframe.observations.empty())
    return core::invalid_argument("an L-frame file names its observation file");
  nlohmann::ordered_json j;
  j["markers_in_world"] = nlohmann::ordered_json::array();
  for (const math::Vec3& p : lframe.markers_in_world) {
    if (!p.allFinite()) return core::invalid_argument("an L-frame marker is not finite");
    j["markers_in_world"].push_back({p.x(), p.y(), p.z()});
  }
  j["observations"] = lframe.observations.generic_string();
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

core::Result<void> write_lframe_json(const std::filesystem::path& file, const LFrameInput& lframe) {
  KINEMA_GET(text, format_lframe_json(lframe));
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
