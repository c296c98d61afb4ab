#include "kinema/io/mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using math::Vec3;

core::Error parse_error(std::string_view name, std::int64_t line, std::int64_t column,
                        std::string message) {
  core::SourceLocation where;
  where.file = std::string(name);
  where.line = line;
  where.column = column;
  return core::parse_error(std::move(message), where);
}

core::Error byte_error(std::string_view name, std::int64_t offset, std::string message) {
  core::SourceLocation where;
  where.file = std::string(name);
  where.byte_offset = offset;
  return core::parse_error(std::move(message), where);
}

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Whitespace-separated tokens of one line, with their columns.
struct Token {
  std::string_view text;
  std::int64_t column = 0;
};

std::vector<Token> split(std::string_view line) {
  std::vector<Token> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start)
      out.push_back({line.substr(start, i - start), static_cast<std::int64_t>(start) + 1});
  }
  return out;
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const char* first = s.data();
  if (!s.empty() && s.front() == '+') ++first;  // from_chars rejects a leading plus
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::int64_t> to_integer(std::string_view s) {
  std::int64_t v = 0;
  const char* first = s.data();
  if (!s.empty() && s.front() == '+') ++first;
  const auto [end, ec] = std::from_chars(first, s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

// Calls `each(line_text, line_number)` for every line (LF or CRLF); stops at the first error.
template <class Each>
std::optional<core::Error> for_each_line(std::string_view text, Each each) {
  std::int64_t number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t end = std::min(text.find('\n', pos), text.size());
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++number;
    if (auto error = each(line, number)) return error;
    pos = end + 1;
  }
  return std::nullopt;
}

void add_fan(std::vector<std::array<int, 3>>& triangles, const std::vector<int>& polygon) {
  for (std::size_t i = 1; i + 1 < polygon.size(); ++i)
    triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// OBJ

core::Result<path::TriangleMeshDesc> parse_obj(std::string_view text, std::string_view name) {
  path::TriangleMeshDesc mesh;
  std::vector<int> polygon;
  auto error = for_each_line(
      text, [&](std::string_view line, std::int64_t number) -> std::optional<core::Error> {
        if (const auto hash = line.find('#'); hash != std::string_view::npos)
          line = line.substr(0, hash);
        const std::vector<Token> tokens = split(line);
        if (tokens.empty()) return std::nullopt;
        const std::string_view keyword = tokens[0].text;
        if (keyword == "v") {
          if (tokens.size() < 4 || tokens.size() > 5)
            return parse_error(
                name, number, tokens[0].column,
                fmt::format("a vertex needs 3 coordinates (and an optional weight), got {}",
                            tokens.size() - 1));
          Vec3 p;
          for (int k = 0; k < 3; ++k) {
            const Token& t = tokens[static_cast<std::size_t>(k) + 1];
            const auto value = to_double(t.text);
            if (!value)
              return parse_error(name, number, t.column,
                                 fmt::format("'{}' is not a finite number", t.text));
            p[k] = *value;
          }
          if (tokens.size() == 5) {
            const auto w = to_double(tokens[4].text);
            if (!w || *w == 0.0)
              return parse_error(name, number, tokens[4].column,
                                 fmt::format("'{}' is not a non-zero weight", tokens[4].text));
            p /= *w;
          }
          if (mesh.vertices.size() >= static_cast<std::size_t>(INT32_MAX))
            return parse_error(name, number, 1, "too many vertices");
          mesh.vertices.push_back(p);
          return std::nullopt;
        }
        if (keyword == "f") {
          if (tokens.size() < 4)
            return parse_error(
                name, number, tokens[0].column,
                fmt::format("a face needs at least 3 corners, got {}", tokens.size() - 1));
          polygon.clear();
          for (std::size_t k = 1; k < tokens.size(); ++k) {
            const Token& t = tokens[k];
            const std::string_view index_text = t.text.substr(0, t.text.find('/'));
            const auto index = to_integer(index_text);
            const auto count = static_cast<std::int64_t>(mesh.vertices.size());
            if (!index)
              return parse_error(name, number, t.column,
                                 fmt::format("'{}' is not a vertex index", t.text));
            const std::int64_t resolved = *index > 0 ? *index - 1 : count + *index;
            if (*index == 0 || resolved < 0 || resolved >= count)
              return parse_error(
                  name, number, t.column,
                  fmt::format("vertex index {} is outside the {} vertices defined so far", *index,
                              count));
            polygon.push_back(static_cast<int>(resolved));
          }
          add_fan(mesh.triangles, polygon);
          return std::nullopt;
        }
        static constexpr std::array<std::string_view, 10> kSkipped = {
            "vt", "vn", "vp", "o", "g", "s", "usemtl", "mtllib", "l", "p"};
        if (std::find(kSkipped.begin(), kSkipped.end(), keyword) != kSkipped.end())
          return std::nullopt;
        return parse_error(name, number, tokens[0].column,
                           fmt::format("unknown OBJ statement '{}'", keyword));
      });
  if (error) return *error;
  if (mesh.triangles.empty()) return parse_error(name, 0, 0, "the OBJ file has no faces");
  return mesh;
}

// ---------------------------------------------------------------------------------------------
// PLY

namespace {

enum class PlyType : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

std::optional<PlyType> ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::kInt8;
  if (s == "uchar" || s == "uint8") return PlyType::kUint8;
  if (s == "short" || s == "int16") return PlyType::kInt16;
  if (s == "ushort" || s == "uint16") return PlyType::kUint16;
  if (s == "int" || s == "int32") return PlyType::kInt32;
  if (s == "uint" || s == "uint32") return PlyType::kUint32;
  if (s == "float" || s == "float32") return PlyType::kFloat32;
  if (s == "double" || s == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

bool is_integer(PlyType t) { return t != PlyType::kFloat32 && t != PlyType::kFloat64; }

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

enum class PlyFormat : std::uint8_t { kAscii, kLittle, kBig };

// Reads one binary scalar at `offset` as double (integers exactly up to 2^53).
double read_binary(std::string_view bytes, std::size_t offset, PlyType t, bool big_endian) {
  unsigned char raw[8];
  const std::size_t n = type_size(t);
  std::memcpy(raw, bytes.data() + offset, n);
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(raw, raw + n);
  switch (t) {
    case PlyType::kInt8: {
      std::int8_t v;
      std::memcpy(&v, raw, 1);
      return v;
    }
    case PlyType::kUint8:
      return raw[0];
    case PlyType::kInt16: {
      std::int16_t v;
      std::memcpy(&v, raw, 2);
      return v;
    }
    case PlyType::kUint16: {
      std::uint16_t v;
      std::memcpy(&v, raw, 2);
      return v;
    }
    case PlyType::kInt32: {
      std::int32_t v;
      std::memcpy(&v, raw, 4);
      return v;
    }
    case PlyType::kUint32: {
      std::uint32_t v;
      std::memcpy(&v, raw, 4);
      return v;
    }
    case PlyType::kFloat32: {
      float v;
      std::memcpy(&v, raw, 4);
      return static_cast<double>(v);
    }
    case PlyType::kFloat64: {
      double v;
      std::memcpy(&v, raw, 8);
      return v;
    }
  }
  return 0.0;
}

// A source of scalar values from the body: ASCII tokens or binary bytes, with locations for errors.
class PlyBody {
 public:
  PlyBody(std::string_view bytes, std::size_t start, std::int64_t first_line, PlyFormat format,
          std::string_view name)
      : bytes_(bytes), pos_(start), line_(first_line), format_(format), name_(name) {}

  // The next value of type t; integers must be whole and in range of t.
  core::Result<double> next(PlyType t) {
    if (format_ != PlyFormat::kAscii) {
      if (bytes_.size() - pos_ < type_size(t))
        return byte_error(name_, static_cast<std::int64_t>(pos_),
                          "the binary body ends early (truncated file)");
      const double v = read_binary(bytes_, pos_, t, format_ == PlyFormat::kBig);
      pos_ += type_size(t);
      if (!std::isfinite(v))
        return byte_error(name_, static_cast<std::int64_t>(pos_ - type_size(t)),
                          "a non-finite number");
      return v;
    }
    while (pos_ < bytes_.size() && (is_space(bytes_[pos_]) || bytes_[pos_] == '\n')) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= bytes_.size())
      return parse_error(name_, line_, 0, "the ASCII body ends early (truncated file)");
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_]) && bytes_[pos_] != '\n') ++pos_;
    const std::string_view token = bytes_.substr(start, pos_ - start);
    const auto v = to_double(token);
    if (!v) return parse_error(name_, line_, 0, fmt::format("'{}' is not a finite number", token));
    if (is_integer(t) && *v != std::floor(*v))
      return parse_error(name_, line_, 0, fmt::format("'{}' is not an integer", token));
    return *v;
  }
  [[nodiscard]] std::size_t offset() const noexcept { return pos_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return bytes_.size() - pos_; }
  [[nodiscard]] core::Error error_here(std::string message) const {
    return format_ == PlyFormat::kAscii
               ? parse_error(name_, line_, 0, std::move(message))
               : byte_error(name_, static_cast<std::int64_t>(pos_), std::move(message));
  }

 private:
  std::string_view bytes_;
  std::size_t pos_;
  std::int64_t line_;
  PlyFormat format_;
  std::string_view name_;
};

// The header: the elements with their properties, the body's format and where the body starts.
struct PlyHeader {
  std::vector<PlyElement> elements;
  PlyFormat format = PlyFormat::kAscii;
  std::size_t body_start = 0;    // byte offset
  std::int64_t line_number = 0;  // of end_header, where checks of the header's claims point
};

// Text lines up to "end_header".
core::Result<PlyHeader> read_ply_header(std::string_view bytes, std::string_view name) {
  PlyHeader header;
  std::vector<PlyElement>& elements = header.elements;
  std::optional<PlyFormat> format;
  std::size_t pos = 0;
  std::int64_t line_number = 0;
  bool ended = false;
  while (pos < bytes.size() && !ended) {
    const std::size_t end = std::min(bytes.find('\n', pos), bytes.size());
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_number;
    pos = end + 1;
    const std::vector<Token> t = split(line);
    if (line_number == 1) {
      if (t.size() != 1 || t[0].text != "ply")
        return parse_error(name, 1, 1, "not a PLY file (the first line must be 'ply')");
      continue;
    }
    if (t.empty()) continue;
    const std::string_view key = t[0].text;
    if (key == "comment" || key == "obj_info") continue;
    if (key == "format") {
      if (t.size() != 3 || t[2].text != "1.0")
        return parse_error(name, line_number, 1,
                           "the format line must read 'format "
                           "<ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (t[1].text == "ascii")
        format = PlyFormat::kAscii;
      else if (t[1].text == "binary_little_endian")
        format = PlyFormat::kLittle;
      else if (t[1].text == "binary_big_endian")
        format = PlyFormat::kBig;
      else
        return parse_error(name, line_number, t[1].column,
                           fmt::format("unknown PLY format '{}'", t[1].text));
    } else if (key == "element") {
      const auto count = t.size() == 3 ? to_integer(t[2].text) : std::nullopt;
      if (!count || *count < 0)
        return parse_error(name, line_number, 1,
                           "an element line must read 'element <name> <count ≥ 0>'");
      elements.push_back({std::string(t[1].text), static_cast<std::uint64_t>(*count), {}});
    } else if (key == "property") {
      if (elements.empty())
        return parse_error(name, line_number, 1, "a property before any element");
      PlyProperty p;
      if (t.size() == 5 && t[1].text == "list") {
        const auto ct = ply_type(t[2].text), it = ply_type(t[3].text);
        if (!ct || !it || !is_integer(*ct))
          return parse_error(name, line_number, t[2].column,
                             "a list property needs an integer count type and a known item type");
        p = {std::string(t[4].text), *it, true, *ct};
      } else if (t.size() == 3) {
        const auto ty = ply_type(t[1].text);
        if (!ty)
          return parse_error(name, line_number, t[1].column,
                             fmt::format("unknown PLY type '{}'", t[1].text));
        p = {std::string(t[2].text), *ty, false, PlyType::kUint8};
      } else {
        return parse_error(name, line_number, 1,
                           "a property line must read 'property <type> <name>' or 'property list "
                           "<count type> <item type> <name>'");
      }
      elements.back().properties.push_back(p);
    } else if (key == "end_header") {
      ended = true;
    } else {
      return parse_error(name, line_number, 1, fmt::format("unknown PLY header line '{}'", key));
    }
  }
  if (!ended) return parse_error(name, line_number, 0, "the PLY header has no 'end_header'");
  if (!format) return parse_error(name, line_number, 0, "the PLY header has no format line");
  header.format = *format;
  header.body_start = std::min(pos, bytes.size());
  header.line_number = line_number;
  return header;
}

// Which properties of an element hold x, y, z and the face's vertex list (−1: none).
struct PlyColumns {
  std::array<int, 3> xyz = {-1, -1, -1};
  int list_index = -1;
};

PlyColumns ply_columns(const PlyElement& element) {
  PlyColumns columns;
  for (std::size_t k = 0; k < element.properties.size(); ++k) {
    const PlyProperty& p = element.properties[k];
    if (!p.list && (p.name == "x" || p.name == "y" || p.name == "z"))
      columns.xyz[static_cast<std::size_t>(p.name[0] - 'x')] = static_cast<int>(k);
    if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index"))
      columns.list_index = static_cast<int>(k);
  }
  return columns;
}

// One element's entries from the body: vertices appended to the mesh, faces fanned into its
// triangles, every other property read past.
core::Result<void> read_ply_entries(PlyBody& body, const PlyElement& element,
                                    const PlyColumns& columns, bool is_vertex, bool is_face,
                                    path::TriangleMeshDesc& mesh) {
  std::vector<int> polygon;
  for (std::uint64_t i = 0; i < element.count; ++i) {
    Vec3 p = Vec3::Zero();
    for (std::size_t k = 0; k < element.properties.size(); ++k) {
      const PlyProperty& prop = element.properties[k];
      if (prop.list) {
        auto n = body.next(prop.count_type);
        if (!n) return n.error();
        if (*n < 0 || *n > static_cast<double>(body.remaining()))
          return is_face ? body.error_here(fmt::format(
                               "a list of {} entries cannot fit in the rest of the file", *n))
                         : body.error_here("a list length is out of range");
        const bool wanted = is_face && static_cast<int>(k) == columns.list_index;
        if (wanted && *n < 3)
          return body.error_here(
              fmt::format("face {} has {} corners; a face needs at least 3", i, *n));
        polygon.clear();
        for (std::int64_t j = 0; j < static_cast<std::int64_t>(*n); ++j) {
          auto v = body.next(prop.type);
          if (!v) return v.error();
          if (wanted) {
            if (!is_integer(prop.type) || *v < 0 || *v >= static_cast<double>(mesh.vertices.size()))
              return body.error_here(
                  fmt::format("face {} uses vertex {}, but there are {} vertices", i, *v,
                              mesh.vertices.size()));
            polygon.push_back(static_cast<int>(*v));
          }
        }
        if (wanted) add_fan(mesh.triangles, polygon);
      } else {
        auto v = body.next(prop.type);
        if (!v) return v.error();
        if (is_vertex) {
          for (int c = 0; c < 3; ++c)
            if (columns.xyz[static_cast<std::size_t>(c)] == static_cast<int>(k)) p[c] = *v;
        }
      }
    }
    if (is_vertex) mesh.vertices.push_back(p);
  }
  return core::ok();
}

}  // namespace

core::Result<path::TriangleMeshDesc> parse_ply(std::string_view bytes, std::string_view name) {
  auto header = read_ply_header(bytes, name);
  if (!header) return header.error();
  const std::int64_t line_number = header->line_number;
  // Where x, y, z and the face list are; counts the body cannot hold are refused before allocating.
  const std::size_t body_bytes = bytes.size() - header->body_start;
  path::TriangleMeshDesc mesh;
  PlyBody body(bytes, header->body_start, line_number + 1, header->format, name);
  bool have_vertices = false, have_faces = false;
  for (const PlyElement& element : header->elements) {
    // Each instance needs at least one byte (binary) or two characters (ASCII "0 ").
    if (element.count > body_bytes)
      return parse_error(
          name, line_number, 0,
          fmt::format("element '{}' claims {} entries, more than the file's {} body bytes can hold",
                      element.name, element.count, body_bytes));
    const PlyColumns columns = ply_columns(element);
    const bool is_vertex = element.name == "vertex";
    const bool is_face = element.name == "face";
    if (is_vertex) {
      if (columns.xyz[0] < 0 || columns.xyz[1] < 0 || columns.xyz[2] < 0)
        return parse_error(name, line_number, 0, "the vertex element lacks an x, y or z property");
      if (element.count > static_cast<std::uint64_t>(INT32_MAX))
        return parse_error(name, line_number, 0, "too many vertices");
      mesh.vertices.reserve(static_cast<std::size_t>(element.count));
      have_vertices = true;
    }
    if (is_face) {
      if (columns.list_index < 0)
        return parse_error(name, line_number, 0, "the face element lacks a vertex_indices list");
      have_faces = true;
    }
    KINEMA_TRY(read_ply_entries(body, element, columns, is_vertex, is_face, mesh));
  }
  if (!have_vertices)
    return parse_error(name, line_number, 0, "the PLY file has no vertex element");
  if (!have_faces || mesh.triangles.empty())
    return parse_error(name, line_number, 0, "the PLY file has no faces");
  return mesh;
}

// ---------------------------------------------------------------------------------------------

core::Result<path::SurfaceMesh> read_mesh(const std::filesystem::path& file) {
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".obj" && extension != ".ply") {
    core::SourceLocation where;
    where.file = file.string();
    return core::make_error(
        core::ErrorCode::kUnsupported,
        fmt::format("unknown mesh format '{}' (expected .obj or .ply)", extension), where);
  }
  auto bytes = core::read_file(file);
  if (!bytes) return bytes.error();
  auto desc =
      extension == ".obj" ? parse_obj(*bytes, file.string()) : parse_ply(*bytes, file.string());
  if (!desc) return desc.error();
  auto mesh = path::SurfaceMesh::build(std::move(*desc));
  if (!mesh) {
    core::Error e = mesh.error();
    e.location.file = file.string();
    return e;
  }
  return mesh;
}

}  // namespace kinema::io
