// The OpenCV-style TOML rigs of Pose2Sim and anipose (io/rig.hpp), read and written.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include <toml.hpp>

#include "json_reader.hpp"
#include "rig_text.hpp"

#include "kinema/io/rig.hpp"
#include "kinema/math/axis_angle.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using detail::shortest;
using mocap::BrownConrady;
using mocap::Camera;
using mocap::Fisheye;
using mocap::Rig;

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

}  // namespace

core::Result<Rig> parse_rig_toml(std::string_view text, std::string_view name,
                                 const RigReadOptions& options) {
  KINEMA_TRY(options.validate());
  if (core::SourceLocation bad = detail::first_invalid_text_byte(text, name); bad.line > 0)
    return core::make_error(ErrorCode::kParse,
                            "not UTF-8 text, or a control character: TOML forbids both", bad);
  static constexpr int kMaxNesting = 32;
  if (const detail::Nesting n = detail::bracket_nesting(text, kMaxNesting); n.depth > kMaxNesting) {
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
  KINEMA_GET(checked, detail::check_cameras(rig, [&](std::size_t i) { return where[i]; }));
  return rig;
}

core::Result<std::string> format_rig_toml(const Rig& rig) {
  KINEMA_TRY(rig.validate());
  std::string out;
  for (const Camera& c : rig.cameras) {
    const mocap::Intrinsics& k = c.intrinsics;
    out += fmt::format("[{}]\n", toml_bare_key(c.name) ? c.name : toml_string(c.name));
    out += fmt::format("name = {}\n", toml_string(c.name));
    out += fmt::format("size = [ {}, {}]\n", shortest(c.width), shortest(c.height));
    out +=
        fmt::format("matrix = [ [ {}, {}, {}], [ 0.0, {}, {}], [ 0.0, 0.0, 1.0]]\n", shortest(k.fx),
                    shortest(k.skew), shortest(k.cx), shortest(k.fy), shortest(k.cy));
    if (const auto* b = std::get_if<BrownConrady>(&c.distortion)) {
      if (b->k3 == 0.0)
        out += fmt::format("distortions = [ {}, {}, {}, {}]\n", shortest(b->k1), shortest(b->k2),
                           shortest(b->p1), shortest(b->p2));
      else
        out += fmt::format("distortions = [ {}, {}, {}, {}, {}]\n", shortest(b->k1),
                           shortest(b->k2), shortest(b->p1), shortest(b->p2), shortest(b->k3));
    } else {
      const auto& f = std::get<Fisheye>(c.distortion);
      out += fmt::format("distortions = [ {}, {}, {}, {}]\n", shortest(f.k1), shortest(f.k2),
                         shortest(f.k3), shortest(f.k4));
    }
    const math::Vec3 r = math::rotvec_from_quat(c.cam_from_world.rotation);
    const math::Vec3& t = c.cam_from_world.translation;
    out += fmt::format("rotation = [ {}, {}, {}]\n", shortest(r.x()), shortest(r.y()),
                       shortest(r.z()));
    out += fmt::format("translation = [ {}, {}, {}]\n", shortest(t.x()), shortest(t.y()),
                       shortest(t.z()));
    out += fmt::format("fisheye = {}\n\n",
                       std::holds_alternative<Fisheye>(c.distortion) ? "true" : "false");
  }
  out += "[metadata]\nadjusted = false\nerror = 0.0\n";
  return out;
}

}  // namespace kinema::io
