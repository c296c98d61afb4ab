#include "kinema/io/rig.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include <toml.hpp>

#include "json_reader.hpp"

#include "kinema/core/file.hpp"
#include "kinema/math/axis_angle.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::json;
using mocap::BrownConrady;
using mocap::Camera;
using mocap::Fisheye;

// Checks every camera and that names are unique; `where(i)` locates camera i.
template <class Where>
core::Result<void> check_cameras(const Rig& rig, Where where) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    if (auto v = c.validate(); !v) {
      core::Error e = v.error();  // the message names the camera
      e.location = where(i);
      return e;
    }
    if (!names.insert(c.name).second)
      return core::make_error(ErrorCode::kInvalidArgument,
                              fmt::format("two cameras are named '{}'", c.name), where(i));
  }
  return core::ok();
}

// ---------------------------------------------------------------- JSON

class RigJsonReader : public detail::JsonReader {
 public:
  using JsonReader::JsonReader;

  core::Result<double> number_field(const json& object, const std::string& p, const char* key,
                                    bool required, double fallback = 0.0) const {
    if (!object.contains(key)) {
      if (required) return fail(p, fmt::format("missing field \"{}\"", key));
      return fallback;
    }
    return number(object[key], p + "/" + key);
  }

  core::Result<Camera> camera(const json& j, const std::string& p) const {
    if (!j.is_object()) return fail(p, fmt::format("a camera is an object, found {}", describe(j)));
    if (auto e =
            only(j, p, {"name", "width", "height", "intrinsics", "distortion", "cam_from_world"}))
      return *e;
    Camera c;
    for (const char* key : {"name", "width", "height", "intrinsics", "cam_from_world"})
      if (!j.contains(key)) return fail(p, fmt::format("missing field \"{}\"", key));
    KINEMA_GET(name, string(j["name"], p + "/name"));
    if (name->empty()) return fail(p + "/name", "a camera name must not be empty");
    c.name = *name;
    KINEMA_GET(width, pixel_count(j["width"], p + "/width"));
    KINEMA_GET(height, pixel_count(j["height"], p + "/height"));
    c.width = *width;
    c.height = *height;

    const json& in = j["intrinsics"];
    const std::string ip = p + "/intrinsics";
    if (!in.is_object())
      return fail(ip, fmt::format("intrinsics are an object, found {}", describe(in)));
    if (auto e = only(in, ip, {"fx", "fy", "cx", "cy", "skew"})) return *e;
    KINEMA_GET(fx, number_field(in, ip, "fx", true));
    KINEMA_GET(fy, number_field(in, ip, "fy", true));
    KINEMA_GET(cx, number_field(in, ip, "cx", true));
    KINEMA_GET(cy, number_field(in, ip, "cy", true));
    KINEMA_GET(skew, number_field(in, ip, "skew", false));
    c.intrinsics = {.fx = *fx, .fy = *fy, .cx = *cx, .cy = *cy, .skew = *skew};

    if (j.contains("distortion")) {
      const json& d = j["distortion"];
      const std::string dp = p + "/distortion";
      if (!d.is_object())
        return fail(dp, fmt::format("a distortion is an object, found {}", describe(d)));
      if (!d.contains("model")) return fail(dp, "missing field \"model\"");
      KINEMA_GET(model, string(d["model"], dp + "/model"));
      if (*model == "brown_conrady") {
        if (auto e = only(d, dp, {"model", "k1", "k2", "p1", "p2", "k3"})) return *e;
        BrownConrady b;
        KINEMA_GET(k1, number_field(d, dp, "k1", false));
        KINEMA_GET(k2, number_field(d, dp, "k2", false));
        KINEMA_GET(p1, number_field(d, dp, "p1", false));
        KINEMA_GET(p2, number_field(d, dp, "p2", false));
        KINEMA_GET(k3, number_field(d, dp, "k3", false));
        b = {.k1 = *k1, .k2 = *k2, .p1 = *p1, .p2 = *p2, .k3 = *k3};
        c.distortion = b;
      } else if (*model == "fisheye") {
        if (auto e = only(d, dp, {"model", "k1", "k2", "k3", "k4"})) return *e;
        KINEMA_GET(k1, number_field(d, dp, "k1", false));
        KINEMA_GET(k2, number_field(d, dp, "k2", false));
        KINEMA_GET(k3, number_field(d, dp, "k3", false));
        KINEMA_GET(k4, number_field(d, dp, "k4", false));
        c.distortion = Fisheye{.k1 = *k1, .k2 = *k2, .k3 = *k3, .k4 = *k4};
      } else {
        return fail(
            dp + "/model",
            fmt::format("unknown distortion model '{}'; use brown_conrady or fisheye", *model));
      }
    }

    const json& pose = j["cam_from_world"];
    const std::string pp = p + "/cam_from_world";
    if (!pose.is_object())
      return fail(pp, fmt::format("cam_from_world is an object, found {}", describe(pose)));
    if (auto e = only(pose, pp, {"rotation", "translation"})) return *e;
    if (!pose.contains("rotation")) return fail(pp, "missing field \"rotation\"");
    if (!pose.contains("translation")) return fail(pp, "missing field \"translation\"");
    const json& r = pose["rotation"];
    if (!r.is_array() || r.size() != 4)
      return fail(pp + "/rotation",
                  fmt::format("expected a quaternion [w, x, y, z], found {}", describe(r)));
    double q[4];
    for (std::size_t k = 0; k < 4; ++k) {
      KINEMA_GET(v, number(r[k], fmt::format("{}/rotation/{}", pp, k)));
      q[k] = *v;
    }
    math::Quat rotation(q[0], q[1], q[2], q[3]);
    const double norm = rotation.norm();
    if (!(std::abs(norm - 1.0) <= 1e-6))
      return fail(pp + "/rotation", fmt::format("the quaternion is not unit (norm {:.9g})", norm));
    rotation.normalize();
    KINEMA_GET(t, vec3(pose["translation"], pp + "/translation"));
    c.cam_from_world = {rotation, *t};
    return c;
  }

  core::Result<Rig> rig(const json& j) const {
    if (!j.is_object())
      return fail("", fmt::format("a rig is an object with \"cameras\", found {}", describe(j)));
    if (auto e = only(j, "", {"cameras", "format", "version"})) return *e;
    if (!j.contains("cameras")) return fail("", "missing field \"cameras\"");
    const json& cams = j["cameras"];
    if (!cams.is_array() || cams.empty())
      return fail("/cameras",
                  fmt::format("expected a non-empty array of cameras, found {}", describe(cams)));
    Rig out;
    for (std::size_t i = 0; i < cams.size(); ++i) {
      KINEMA_GET(c, camera(cams[i], fmt::format("/cameras/{}", i)));
      out.cameras.push_back(std::move(*c));
    }
    KINEMA_GET(checked, check_cameras(out, [&](std::size_t i) {
                 return locate_json_pointer(text_, fmt::format("/cameras/{}", i), file_);
               }));
    return out;
  }
};

// ---------------------------------------------------------------- TOML

using TomlValue = toml::value;  // tables are unordered: cameras are put back in file order by line

core::SourceLocation toml_location(const TomlValue& v, std::string_view file) {
  core::SourceLocation loc;
  loc.file = std::string(file);
  const toml::source_location where = v.location();
  loc.line = where.line();
  loc.column = where.column();
  return loc;
}

class TomlReader {
 public:
  TomlReader(std::string_view file, double unit) : file_(file), unit_(unit) {}

  core::Error fail(const TomlValue& v, const std::string& message) const {
    return core::make_error(ErrorCode::kParse, message, toml_location(v, file_));
  }

  core::Result<const TomlValue*> field(const TomlValue& table, const std::string& camera,
                                       const char* key) const {
    if (!table.contains(key))
      return fail(table, fmt::format("camera '{}' has no \"{}\"", camera, key));
    return &table.at(key);
  }

  core::Result<double> number(const TomlValue& v, const std::string& what) const {
    double x = 0.0;
    if (v.is_floating())
      x = v.as_floating();
    else if (v.is_integer())
      x = static_cast<double>(v.as_integer());
    else
      return fail(v, fmt::format("{} must be a number", what));
    if (!std::isfinite(x)) return fail(v, fmt::format("{} is not finite", what));
    return x;
  }

  core::Result<std::vector<double>> numbers(const TomlValue& v, const std::string& what,
                                            std::size_t min_count, std::size_t max_count) const {
    if (!v.is_array()) return fail(v, fmt::format("{} must be an array of numbers", what));
    const auto& a = v.as_array();
    if (a.size() < min_count || a.size() > max_count)
      return fail(v, min_count == max_count
                         ? fmt::format("{} must hold {} numbers, not {}", what, min_count, a.size())
                         : fmt::format("{} must hold {} to {} numbers, not {}", what, min_count,
                                       max_count, a.size()));
    std::vector<double> out;
    for (const auto& e : a) {
      KINEMA_GET(x, number(e, what));
      out.push_back(*x);
    }
    return out;
  }

  core::Result<Camera> camera(const std::string& key, const TomlValue& t) const {
    if (!t.is_table())
      return fail(t, fmt::format("'{}' must be a table of camera parameters", key));
    Camera c;
    c.name = key;
    if (t.contains("name")) {
      const TomlValue& n = t.at("name");
      if (!n.is_string()) return fail(n, fmt::format("camera '{}': name must be a string", key));
      c.name = n.as_string().str;
      if (c.name.empty()) return fail(n, fmt::format("camera '{}': name must not be empty", key));
    }
    KINEMA_GET(size_v, field(t, key, "size"));
    KINEMA_GET(size,
               numbers(**size_v, fmt::format("camera '{}': size [width, height]", key), 2, 2));
    for (double s : *size)
      if (!(s >= 1.0 && s <= 1e6 && s == std::round(s)))
        return fail(
            **size_v,
            fmt::format("camera '{}': size must be two positive whole numbers of pixels", key));
    c.width = static_cast<int>((*size)[0]);
    c.height = static_cast<int>((*size)[1]);

    KINEMA_GET(k_v, field(t, key, "matrix"));
    const TomlValue& kv = **k_v;
    if (!kv.is_array() || kv.as_array().size() != 3)
      return fail(kv, fmt::format("camera '{}': matrix must be 3 rows of 3 numbers", key));
    double k[3][3];
    for (int r = 0; r < 3; ++r) {
      KINEMA_GET(row, numbers(kv.as_array()[static_cast<std::size_t>(r)],
                              fmt::format("camera '{}': matrix row {}", key, r + 1), 3, 3));
      for (int col = 0; col < 3; ++col) k[r][col] = (*row)[static_cast<std::size_t>(col)];
    }
    if (k[1][0] != 0.0 || k[2][0] != 0.0 || k[2][1] != 0.0 || k[2][2] != 1.0)
      return fail(
          kv, fmt::format("camera '{}': matrix must be upper triangular with K[2][2] = 1", key));
    c.intrinsics = {.fx = k[0][0], .fy = k[1][1], .cx = k[0][2], .cy = k[1][2], .skew = k[0][1]};

    bool fisheye = false;
    if (t.contains("fisheye")) {
      const TomlValue& f = t.at("fisheye");
      if (!f.is_boolean())
        return fail(f, fmt::format("camera '{}': fisheye must be true or false", key));
      fisheye = f.as_boolean();
    }
    if (t.contains("distortions")) {
      const TomlValue& dv = t.at("distortions");
      KINEMA_GET(d, numbers(dv, fmt::format("camera '{}': distortions", key), fisheye ? 4 : 4,
                            fisheye ? 4 : 5));
      if (fisheye) {
        c.distortion = Fisheye{.k1 = (*d)[0], .k2 = (*d)[1], .k3 = (*d)[2], .k4 = (*d)[3]};
      } else {
        c.distortion = BrownConrady{.k1 = (*d)[0],
                                    .k2 = (*d)[1],
                                    .p1 = (*d)[2],
                                    .p2 = (*d)[3],
                                    .k3 = d->size() > 4 ? (*d)[4] : 0.0};
      }
    } else if (fisheye) {
      c.distortion = Fisheye{};
    }

    KINEMA_GET(r_v, field(t, key, "rotation"));
    KINEMA_GET(
        r, numbers(**r_v, fmt::format("camera '{}': rotation (a Rodrigues vector)", key), 3, 3));
    KINEMA_GET(tr_v, field(t, key, "translation"));
    KINEMA_GET(tr, numbers(**tr_v, fmt::format("camera '{}': translation", key), 3, 3));
    c.cam_from_world.rotation = math::quat_from_rotvec(math::Vec3((*r)[0], (*r)[1], (*r)[2]));
    c.cam_from_world.translation = math::Vec3((*tr)[0], (*tr)[1], (*tr)[2]) * unit_;
    return c;
  }

 private:
  std::string_view file_;
  double unit_;
};

// The deepest nesting of brackets and braces (TOML arrays and inline tables, YAML flow collections)
// outside strings and comments, with the line of its first excess. toml11 and yaml-cpp parse
// nesting recursively: deep input is refused before it is parsed.
struct Nesting {
  int depth = 0;
  std::int64_t line = 0;
};
Nesting toml_nesting(std::string_view text, int limit) {
  Nesting out;
  int depth = 0;
  std::int64_t line = 1;
  char quote = 0;  // inside a '…' or "…" string (or its triple form)
  bool triple = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (quote != 0) {
      if (c == '\\' && quote == '"') {
        ++i;
        continue;
      }
      if (c == quote) {
        if (!triple)
          quote = 0;
        else if (text.substr(i, 3) == std::string(3, quote)) {
          quote = 0;
          i += 2;
        }
      } else if (c == '\n' && !triple) {
        quote = 0;  // an unterminated string: toml11 reports it
      }
      continue;
    }
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      if (i < text.size()) ++line;
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
      triple = text.substr(i, 3) == std::string(3, c);
      if (triple) i += 2;
      continue;
    }
    if (c == '[' || c == '{') {
      if (++depth > out.depth) out.depth = depth;
      if (depth > limit && out.line == 0) out.line = line;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return out;
}

// TOML is UTF-8 without control characters other than tab, LF and CR. toml11 3.7 reads past its
// buffer on some invalid UTF-8 (found by fuzz_rig_toml), so the text is checked before it is
// parsed. The first offending byte's line and column, or line 0 when the text is clean.
core::SourceLocation first_invalid_toml_byte(std::string_view text, std::string_view file) {
  std::int64_t line = 1;
  std::int64_t column = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const auto b = static_cast<unsigned char>(text[i]);
    std::size_t length = 0;
    std::uint32_t cp = 0;
    if (b < 0x80) {
      length = 1;
      cp = b;
    } else if ((b & 0xE0) == 0xC0) {
      length = 2;
      cp = b & 0x1F;
    } else if ((b & 0xF0) == 0xE0) {
      length = 3;
      cp = b & 0x0F;
    } else if ((b & 0xF8) == 0xF0) {
      length = 4;
      cp = b & 0x07;
    }
    bool ok = length > 0 && i + length <= text.size();
    for (std::size_t k = 1; ok && k < length; ++k) {
      const auto c = static_cast<unsigned char>(text[i + k]);
      ok = (c & 0xC0) == 0x80;
      cp = (cp << 6) | (c & 0x3F);
    }
    static constexpr std::uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    ok = ok && cp >= kMin[length] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    ok = ok && !((cp < 0x20 && cp != '\t' && cp != '\n' && cp != '\r') || cp == 0x7F);
    if (!ok) {
      core::SourceLocation loc;
      loc.file = std::string(file);
      loc.line = line;
      loc.column = column;
      return loc;
    }
    if (cp == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
  return {};
}

// YAML also nests block collections on one line ("- - - x", "? ? x"): the longest such run of
// indicators at a line's start, and its line.
Nesting yaml_inline_block_nesting(std::string_view text) {
  Nesting out;
  std::int64_t line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && text[i] == ' ') ++i;
    int run = 0;
    while (i + 1 < text.size() && (text[i] == '-' || text[i] == '?' || text[i] == ':') &&
           text[i + 1] == ' ') {
      ++run;
      i += 2;
      while (i < text.size() && text[i] == ' ') ++i;
    }
    if (run > out.depth) {
      out.depth = run;
      out.line = line;
    }
    while (i < text.size() && text[i] != '\n') ++i;
    ++i;
    ++line;
  }
  return out;
}

std::string first_line_of_toml_error(const std::string& what) {
  std::string line = what.substr(0, what.find('\n'));
  static constexpr std::string_view kTag = "[error] ";
  if (line.rfind(kTag, 0) == 0) line.erase(0, kTag.size());
  if (line.rfind("toml::", 0) == 0) {
    const std::size_t colon = line.find(": ");
    if (colon != std::string::npos) line.erase(0, colon + 2);
  }
  return line.empty() ? std::string("not valid TOML") : line;
}

// ---------------------------------------------------------------- OpenCV YAML

core::SourceLocation yaml_location(const YAML::Mark& mark, std::string_view file) {
  core::SourceLocation loc;
  loc.file = std::string(file);
  if (mark.line >= 0) {
    loc.line = mark.line + 1;
    loc.column = mark.column + 1;
  }
  return loc;
}

// OpenCV's FileStorage writes "%YAML:1.0", which YAML 1.2 parsers read as an unknown directive;
// it is rewritten to "%YAML 1.0"-free text by dropping the directive line (same line count kept).
std::string without_opencv_directive(std::string_view text) {
  std::string s(text);
  if (s.rfind("%YAML:", 0) == 0) {
    const std::size_t end = s.find('\n');
    s.replace(0, end == std::string::npos ? s.size() : end, "");
  }
  return s;
}

class YamlReader {
 public:
  explicit YamlReader(std::string_view file) : file_(file) {}

  core::Error fail(const YAML::Node& n, const std::string& message) const {
    return core::make_error(ErrorCode::kParse, message, yaml_location(n.Mark(), file_));
  }

  // An !!opencv-matrix (rows, cols, dt, data) as row-major numbers.
  core::Result<std::vector<double>> matrix(const YAML::Node& n, const std::string& key, int* rows,
                                           int* cols) const {
    if (!n.IsMap() || !n["rows"] || !n["cols"] || !n["data"])
      return fail(n, fmt::format("'{}' must be an opencv-matrix (rows, cols, dt, data)", key));
    int r = 0;
    int c = 0;
    try {
      r = n["rows"].as<int>();
      c = n["cols"].as<int>();
    } catch (const YAML::Exception&) {
      return fail(n, fmt::format("'{}': rows and cols must be whole numbers", key));
    }
    const YAML::Node data = n["data"];
    if (r <= 0 || c <= 0 || r > 64 || c > 64 || !data.IsSequence() ||
        data.size() != static_cast<std::size_t>(r) * static_cast<std::size_t>(c))
      return fail(n, fmt::format("'{}': data must hold rows × cols numbers", key));
    std::vector<double> out;
    for (const auto& e : data) {
      double v = 0.0;
      try {
        v = e.as<double>();
      } catch (const YAML::Exception&) {
        return fail(e, fmt::format("'{}': data holds something that is not a number", key));
      }
      if (!std::isfinite(v))
        return fail(e, fmt::format("'{}': data holds a number that is not finite", key));
      out.push_back(v);
    }
    *rows = r;
    *cols = c;
    return out;
  }

  core::Result<int> whole(const YAML::Node& n, const std::string& key) const {
    try {
      const int v = n.as<int>();
      if (v > 0 && v <= 1'000'000) return v;
    } catch (const YAML::Exception&) {
    }
    return fail(n, fmt::format("'{}' must be a positive whole number of pixels", key));
  }

  core::Result<Camera> camera(const YAML::Node& root, const char* k_key, const char* d_key,
                              std::string name) const {
    Camera c;
    c.name = std::move(name);
    int rows = 0;
    int cols = 0;
    KINEMA_GET(k, matrix(root[k_key], k_key, &rows, &cols));
    if (rows != 3 || cols != 3) return fail(root[k_key], fmt::format("'{}' must be 3 × 3", k_key));
    const std::vector<double>& K = *k;
    if (K[3] != 0.0 || K[6] != 0.0 || K[7] != 0.0 || K[8] != 1.0)
      return fail(root[k_key],
                  fmt::format("'{}' must be upper triangular with K[2][2] = 1", k_key));
    c.intrinsics = {.fx = K[0], .fy = K[4], .cx = K[2], .cy = K[5], .skew = K[1]};
    if (d_key != nullptr && root[d_key]) {
      KINEMA_GET(d, matrix(root[d_key], d_key, &rows, &cols));
      if (d->size() != 4 && d->size() != 5) {
        return core::make_error(
            ErrorCode::kUnsupported,
            fmt::format("'{}' has {} coefficients; kinema's Brown–Conrady model takes 4 or 5 "
                        "(k1 k2 p1 p2 [k3]), not OpenCV's rational or thin-prism terms",
                        d_key, d->size()),
            yaml_location(root[d_key].Mark(), file_));
      }
      const std::vector<double>& D = *d;
      c.distortion = BrownConrady{
          .k1 = D[0], .k2 = D[1], .p1 = D[2], .p2 = D[3], .k3 = D.size() > 4 ? D[4] : 0.0};
    }
    return c;
  }

  std::string_view file_;
};

// Numbers for text output: the shortest form that reads back to the same double.
std::string num(double v) { return fmt::format("{}", v); }

bool toml_bare_key(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-';
  });
}

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20 ||
        ch == 0x7F) {  // TOML forbids raw control characters
      out += fmt::format("\\u{:04X}", static_cast<unsigned>(static_cast<unsigned char>(ch)));
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

core::Result<void> check_for_writing(const Rig& rig) {
  if (rig.cameras.empty())
    return core::make_error(ErrorCode::kInvalidArgument, "a rig needs at least one camera");
  for (const Camera& c : rig.cameras)
    if (c.name.empty())
      return core::make_error(ErrorCode::kInvalidArgument, "every camera of a rig needs a name");
  return check_cameras(rig, [](std::size_t) { return core::SourceLocation{}; });
}

}  // namespace

core::Result<RigFormat> rig_format_of(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  if (ext == ".json") return RigFormat::kJson;
  if (ext == ".toml") return RigFormat::kToml;
  if (ext == ".yml" || ext == ".yaml") return RigFormat::kOpenCvYaml;
  return core::make_error(
      ErrorCode::kInvalidArgument,
      fmt::format("'{}': a rig file ends in .json, .toml or .yml/.yaml", file.string()));
}

core::Result<Rig> parse_rig_json(std::string_view text, std::string_view name) {
  auto document = detail::parse_json_document(text, name);
  if (!document) return document.error();
  return RigJsonReader(text, name).rig(*document);
}

core::Result<Rig> parse_rig_toml(std::string_view text, std::string_view name,
                                 const RigReadOptions& options) {
  if (!(options.length_unit_m > 0.0) || !std::isfinite(options.length_unit_m))
    return core::make_error(ErrorCode::kInvalidArgument,
                            "the rig length unit must be a positive number of metres");
  if (core::SourceLocation bad = first_invalid_toml_byte(text, name); bad.line > 0)
    return core::make_error(ErrorCode::kParse,
                            "not UTF-8 text, or a control character: TOML forbids both", bad);
  static constexpr int kMaxNesting = 32;
  if (const Nesting n = toml_nesting(text, kMaxNesting); n.depth > kMaxNesting) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    loc.line = n.line;
    return core::make_error(
        ErrorCode::kParse,
        fmt::format("arrays or tables nested deeper than {} levels: this is no camera rig",
                    kMaxNesting),
        loc);
  }
  TomlValue document;
  try {
    std::istringstream stream{std::string(text)};
    document = toml::parse(stream, std::string(name));
  } catch (const toml::exception& e) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    loc.line = e.location().line();
    loc.column = e.location().column();
    return core::make_error(ErrorCode::kParse, first_line_of_toml_error(e.what()), loc);
  } catch (const std::exception& e) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    return core::make_error(ErrorCode::kParse, first_line_of_toml_error(e.what()), loc);
  }
  const TomlReader reader(name, options.length_unit_m);
  // toml11 keeps tables in a hash map: visit them in the order of the file.
  std::vector<std::pair<const std::string*, const TomlValue*>> tables;
  for (const auto& [key, value] : document.as_table())
    if (key != "metadata") tables.emplace_back(&key, &value);
  const auto position = [](const TomlValue* v) {
    const toml::source_location loc = v->location();
    return std::pair<std::uint_least32_t, std::uint_least32_t>(loc.line(), loc.column());
  };
  std::sort(tables.begin(), tables.end(), [&](const auto& a, const auto& b) {
    return position(a.second) != position(b.second) ? position(a.second) < position(b.second)
                                                    : *a.first < *b.first;
  });
  Rig rig;
  std::vector<core::SourceLocation> where;
  for (const auto& [key_ptr, value_ptr] : tables) {
    const std::string& key = *key_ptr;
    const TomlValue& value = *value_ptr;
    KINEMA_GET(c, reader.camera(key, value));
    rig.cameras.push_back(std::move(*c));
    where.push_back(toml_location(value, name));
  }
  if (rig.cameras.empty()) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    loc.line = 1;
    return core::make_error(ErrorCode::kParse, "the TOML file holds no camera table", loc);
  }
  KINEMA_GET(checked, check_cameras(rig, [&](std::size_t i) { return where[i]; }));
  return rig;
}

core::Result<Rig> parse_rig_opencv_yaml(std::string_view text, std::string_view name,
                                        const RigReadOptions& options) {
  if (!(options.length_unit_m > 0.0) || !std::isfinite(options.length_unit_m))
    return core::make_error(ErrorCode::kInvalidArgument,
                            "the rig length unit must be a positive number of metres");
  // yaml-cpp recurses too; its quoting is alike.
  Nesting n = toml_nesting(text, 32);
  if (const Nesting block = yaml_inline_block_nesting(text); block.depth > 16 && n.depth <= 32) {
    n.depth = 33;
    n.line = block.line;
  }
  if (n.depth > 32) {
    core::SourceLocation loc;
    loc.file = std::string(name);
    loc.line = n.line;
    return core::make_error(ErrorCode::kParse,
                            "sequences or maps nested too deep: this is no calibration", loc);
  }
  YAML::Node root;
  try {
    root = YAML::Load(without_opencv_directive(text));
  } catch (const YAML::Exception& e) {
    return core::make_error(ErrorCode::kParse, e.msg.empty() ? "not valid YAML" : e.msg,
                            yaml_location(e.mark, name));
  }
  const YamlReader reader(name);
  core::SourceLocation top;
  top.file = std::string(name);
  top.line = 1;
  if (!root.IsMap())
    return core::make_error(ErrorCode::kParse,
                            "an OpenCV calibration file is a map of named values", top);
  Rig rig;
  const auto size_of = [&](Camera& c) -> core::Result<void> {
    for (const char* w : {"image_width", "imageWidth"})
      if (root[w]) {
        KINEMA_GET(v, reader.whole(root[w], w));
        c.width = *v;
      }
    for (const char* h : {"image_height", "imageHeight"})
      if (root[h]) {
        KINEMA_GET(v, reader.whole(root[h], h));
        c.height = *v;
      }
    if (root["image_size"]) {
      const YAML::Node s = root["image_size"];
      if (!s.IsSequence() || s.size() != 2)
        return reader.fail(s, "'image_size' must be [width, height]");
      KINEMA_GET(w, reader.whole(s[0], "image_size"));
      KINEMA_GET(h, reader.whole(s[1], "image_size"));
      c.width = *w;
      c.height = *h;
    }
    if (c.width == 0 || c.height == 0)
      return core::make_error(ErrorCode::kParse,
                              "the file gives no image size (image_width and image_height)", top);
    return core::ok();
  };
  static constexpr std::pair<const char*, const char*> kSingle[] = {
      {"camera_matrix", "distortion_coefficients"}, {"cameraMatrix", "distCoeffs"}, {"K", "D"}};
  bool found = false;
  for (const auto& [k_key, d_key] : kSingle) {
    if (!root[k_key]) continue;
    KINEMA_GET(c, reader.camera(root, k_key, d_key, "camera"));
    KINEMA_GET(sized, size_of(*c));
    rig.cameras.push_back(std::move(*c));
    found = true;
    break;
  }
  if (!found && root["M1"] && root["M2"]) {
    KINEMA_GET(a, reader.camera(root, "M1", "D1", "camera1"));
    KINEMA_GET(b, reader.camera(root, "M2", "D2", "camera2"));
    KINEMA_GET(sized_a, size_of(*a));
    b->width = a->width;
    b->height = a->height;
    if (root["R"] && root["T"]) {
      int rows = 0;
      int cols = 0;
      KINEMA_GET(r, reader.matrix(root["R"], "R", &rows, &cols));
      math::Mat3 R;
      if (rows == 3 && cols == 3) {
        for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = (*r)[static_cast<std::size_t>(i)];
      } else if (rows * cols == 3) {
        R = math::matrix_from_rotvec(math::Vec3((*r)[0], (*r)[1], (*r)[2]));
      } else {
        return reader.fail(root["R"], "'R' must be a 3 × 3 rotation matrix or a Rodrigues vector");
      }
      if (!((R.transpose() * R - math::Mat3::Identity()).norm() < 1e-6) || !(R.determinant() > 0.0))
        return reader.fail(root["R"], "'R' is not a rotation matrix");
      KINEMA_GET(t, reader.matrix(root["T"], "T", &rows, &cols));
      if (rows * cols != 3) return reader.fail(root["T"], "'T' must hold 3 numbers");
      b->cam_from_world.rotation = math::Quat(R).normalized();
      b->cam_from_world.translation = math::Vec3((*t)[0], (*t)[1], (*t)[2]) * options.length_unit_m;
    }
    rig.cameras.push_back(std::move(*a));
    rig.cameras.push_back(std::move(*b));
    found = true;
  }
  if (!found)
    return core::make_error(
        ErrorCode::kParse,
        "no camera matrix found (camera_matrix, cameraMatrix, K, or a stereo pair M1 and M2)", top);
  KINEMA_GET(checked, check_cameras(rig, [&](std::size_t) { return top; }));
  return rig;
}

core::Result<Rig> read_rig(const std::filesystem::path& file, const RigReadOptions& options) {
  KINEMA_GET(format, rig_format_of(file));
  KINEMA_GET(text, core::read_file(file));
  switch (*format) {
    case RigFormat::kJson:
      return parse_rig_json(*text, file.string());
    case RigFormat::kToml:
      return parse_rig_toml(*text, file.string(), options);
    case RigFormat::kOpenCvYaml:
      return parse_rig_opencv_yaml(*text, file.string(), options);
  }
  return core::make_error(ErrorCode::kInvalidArgument, "unknown rig format");
}

core::Result<std::string> format_rig_json(const Rig& rig) {
  KINEMA_GET(checked, check_for_writing(rig));
  json cams = json::array();
  for (const Camera& c : rig.cameras) {
    json cam;
    cam["name"] = c.name;
    cam["width"] = c.width;
    cam["height"] = c.height;
    const mocap::Intrinsics& k = c.intrinsics;
    cam["intrinsics"] = {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"skew", k.skew}};
    if (const auto* b = std::get_if<BrownConrady>(&c.distortion)) {
      cam["distortion"] = {{"model", "brown_conrady"},
                           {"k1", b->k1},
                           {"k2", b->k2},
                           {"p1", b->p1},
                           {"p2", b->p2},
                           {"k3", b->k3}};
    } else {
      const auto& f = std::get<Fisheye>(c.distortion);
      cam["distortion"] = {
          {"model", "fisheye"}, {"k1", f.k1}, {"k2", f.k2}, {"k3", f.k3}, {"k4", f.k4}};
    }
    const math::Quat& q = c.cam_from_world.rotation;
    const math::Vec3& t = c.cam_from_world.translation;
    cam["cam_from_world"] = {{"rotation", {q.w(), q.x(), q.y(), q.z()}},
                             {"translation", {t.x(), t.y(), t.z()}}};
    cams.push_back(std::move(cam));
  }
  json doc;
  doc["format"] = "kinema-rig";
  doc["version"] = 1;
  doc["cameras"] = std::move(cams);
  return doc.dump(2) + "\n";
}

core::Result<std::string> format_rig_toml(const Rig& rig) {
  KINEMA_GET(checked, check_for_writing(rig));
  std::string out;
  for (const Camera& c : rig.cameras) {
    const mocap::Intrinsics& k = c.intrinsics;
    out += fmt::format("[{}]\n", toml_bare_key(c.name) ? c.name : toml_string(c.name));
    out += fmt::format("name = {}\n", toml_string(c.name));
    out += fmt::format("size = [ {}, {}]\n", num(c.width), num(c.height));
    out += fmt::format("matrix = [ [ {}, {}, {}], [ 0.0, {}, {}], [ 0.0, 0.0, 1.0]]\n", num(k.fx),
                       num(k.skew), num(k.cx), num(k.fy), num(k.cy));
    if (const auto* b = std::get_if<BrownConrady>(&c.distortion)) {
      if (b->k3 == 0.0)
        out += fmt::format("distortions = [ {}, {}, {}, {}]\n", num(b->k1), num(b->k2), num(b->p1),
                           num(b->p2));
      else
        out += fmt::format("distortions = [ {}, {}, {}, {}, {}]\n", num(b->k1), num(b->k2),
                           num(b->p1), num(b->p2), num(b->k3));
    } else {
      const auto& f = std::get<Fisheye>(c.distortion);
      out += fmt::format("distortions = [ {}, {}, {}, {}]\n", num(f.k1), num(f.k2), num(f.k3),
                         num(f.k4));
    }
    const math::Vec3 r = math::rotvec_from_quat(c.cam_from_world.rotation);
    const math::Vec3& t = c.cam_from_world.translation;
    out += fmt::format("rotation = [ {}, {}, {}]\n", num(r.x()), num(r.y()), num(r.z()));
    out += fmt::format("translation = [ {}, {}, {}]\n", num(t.x()), num(t.y()), num(t.z()));
    out += fmt::format("fisheye = {}\n\n",
                       std::holds_alternative<Fisheye>(c.distortion) ? "true" : "false");
  }
  out += "[metadata]\nadjusted = false\nerror = 0.0\n";
  return out;
}

core::Result<void> write_rig(const std::filesystem::path& file, const Rig& rig) {
  KINEMA_GET(format, rig_format_of(file));
  core::Result<std::string> text = core::make_error(ErrorCode::kUnsupported, "");
  switch (*format) {
    case RigFormat::kJson:
      text = format_rig_json(rig);
      break;
    case RigFormat::kToml:
      text = format_rig_toml(rig);
      break;
    case RigFormat::kOpenCvYaml:
      return core::make_error(
          ErrorCode::kUnsupported,
          fmt::format("'{}': kinema reads OpenCV YAML but writes rigs as .json or .toml",
                      file.string()));
  }
  if (!text) return text.error();
  return core::write_file_atomic(file, *text);
}

}  // namespace kinema::io
