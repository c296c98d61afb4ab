// Reading C3D: the header block, the parameter section, then the derived metadata (labels,
// rates, analog scaling, events, force platforms) and the data section (c3d_data.cpp).
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>

#include "c3d_bytes.hpp"
#include "c3d_decode.hpp"
#include "c3d_detail.hpp"

#include "kinema/core/enum_names.hpp"
#include "kinema/io/c3d.hpp"

namespace kinema::io {

using detail::C3dBytes;
using detail::kC3dBlock;

std::string_view to_string(C3dProcessor processor) noexcept {
  switch (processor) {
    case C3dProcessor::kIntel:
      return "intel";
    case C3dProcessor::kDec:
      return "dec";
    case C3dProcessor::kMips:
      return "mips";
  }
  return "intel";
}

core::Result<C3dProcessor> parse_c3d_processor(std::string_view name) {
  static constexpr std::array kAll{C3dProcessor::kIntel, C3dProcessor::kDec, C3dProcessor::kMips};
  return core::parse_enum(name, kAll, "C3D processor");
}

std::string_view to_string(C3dStorage storage) noexcept {
  return storage == C3dStorage::kInteger ? "integer" : "float";
}

core::Result<C3dStorage> parse_c3d_storage(std::string_view name) {
  static constexpr std::array kAll{C3dStorage::kInteger, C3dStorage::kFloat};
  return core::parse_enum(name, kAll, "C3D storage");
}

std::size_t C3dParameter::count() const noexcept {
  std::size_t n = 1;
  for (int d : dimensions) n *= static_cast<std::size_t>(d);
  return n;
}

std::vector<std::string> C3dParameter::strings() const {
  std::vector<std::string> out;
  if (type != C3dType::kChar) return out;
  const std::size_t width =
      dimensions.empty() ? chars.size() : static_cast<std::size_t>(dimensions.front());
  std::size_t n = 1;
  for (std::size_t i = 1; i < dimensions.size(); ++i) n *= static_cast<std::size_t>(dimensions[i]);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t begin = std::min(chars.size(), i * width);
    out.push_back(detail::trim_c3d_text(std::string_view(chars).substr(begin, width)));
  }
  return out;
}

std::int64_t C3dParameter::count_value(std::size_t i) const noexcept {
  if (i >= numbers.size()) return 0;
  const double v = numbers[i];
  if (!std::isfinite(v) || v < -32768.0 || v > 4.0e9) return 0;
  if (type == C3dType::kInt16 && v < 0) return static_cast<std::int64_t>(v) + 65536;
  if (type == C3dType::kByte && v < 0) return static_cast<std::int64_t>(v) + 256;
  return static_cast<std::int64_t>(v);
}

namespace {

bool iequal(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::toupper(static_cast<unsigned char>(x)) ==
                  std::toupper(static_cast<unsigned char>(y));
         });
}

}  // namespace

const C3dParameter* C3dFile::find(std::string_view group, std::string_view name) const {
  for (const auto& p : parameters)
    if (iequal(p.group, group) && iequal(p.name, name)) return &p;
  return nullptr;
}

double c3d_unit_scale(std::string_view units) noexcept {
  std::string u;
  for (char c : units)
    if (!std::isspace(static_cast<unsigned char>(c)))
      u += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (u.empty() || u == "mm") return 1e-3;
  if (u == "cm") return 1e-2;
  if (u == "m") return 1.0;
  if (u == "in") return 0.0254;
  if (u == "ft") return 0.3048;
  return 0.0;
}

namespace detail {

std::string trim_c3d_text(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
  return std::string(s);
}

core::Error c3d_error(std::string_view name, std::size_t offset, std::string message) {
  return core::parse_error(std::move(message), {.file = std::string(name),
                                                .byte_offset = static_cast<std::int64_t>(offset)});
}

}  // namespace detail

namespace {

using detail::c3d_error;

struct Reader {
  std::string_view name;
  C3dBytes in;
  C3dFile file;
  C3dHeader header;
};

// ------------------------------------------------------------------------------- the header

core::Result<C3dProcessor> processor_of(std::span<const std::uint8_t> bytes,
                                        std::string_view name) {
  if (bytes.size() < kC3dBlock)
    return c3d_error(name, 0,
                     fmt::format("the file has {} bytes; a C3D file starts with a 512-byte header",
                                 bytes.size()));
  if (bytes[1] != detail::kC3dKey)
    return c3d_error(name, 1,
                     fmt::format("not a C3D file: its second byte is {}, not 80", bytes[1]));
  if (bytes[0] == 0) return c3d_error(name, 0, "the header names parameter block 0");
  const std::size_t start = (static_cast<std::size_t>(bytes[0]) - 1) * kC3dBlock;
  if (start + 4 > bytes.size())
    return c3d_error(name, 0,
                     fmt::format("the parameter section starts at block {} (byte {}), past the "
                                 "end of the file ({} bytes)",
                                 bytes[0], start, bytes.size()));
  switch (bytes[start + 3]) {
    case detail::kC3dIntelCode:
      return C3dProcessor::kIntel;
    case detail::kC3dDecCode:
      return C3dProcessor::kDec;
    case detail::kC3dMipsCode:
      return C3dProcessor::kMips;
    default:
      return c3d_error(name, start + 3,
                       fmt::format("unknown processor type {} (84 is Intel, 85 DEC, 86 MIPS)",
                                   bytes[start + 3]));
  }
}

// Header word w (1-based) starts at byte 2 (w − 1).
constexpr std::size_t word(int w) { return 2 * static_cast<std::size_t>(w - 1); }

void read_header(Reader& r) {
  const C3dBytes& in = r.in;
  C3dHeader& h = r.header;
  h.parameter_block = in.u8(0);
  h.points = in.u16(word(2));
  h.analog_values_per_frame = in.u16(word(3));
  h.first_frame = in.u16(word(4));
  h.last_frame = in.u16(word(5));
  h.max_gap = in.u16(word(6));
  h.scale = in.f32(word(7));
  h.data_block = in.u16(word(9));
  h.analog_samples_per_frame = in.u16(word(10));
  h.rate = in.f32(word(11));
  // Events: word 150 = 12345 for 4-character labels, 151 the count, 153… the times, 189… the
  // display flags (one byte each), 199… the labels.
  const bool four_chars = in.u16(word(150)) == 12345;
  const int count = std::min<int>(in.u16(word(151)), 18);
  for (int i = 0; i < count; ++i) {
    C3dEvent e;
    e.time_s = in.f32(word(153) + 4 * static_cast<std::size_t>(i));
    e.display_flag = in.u8(word(189) + static_cast<std::size_t>(i));
    const std::size_t width = four_chars ? 4 : 2;
    std::string label;
    for (std::size_t k = 0; k < width; ++k)
      label += static_cast<char>(in.u8(word(199) + width * static_cast<std::size_t>(i) + k));
    e.label = detail::trim_c3d_text(label);
    h.events.push_back(std::move(e));
  }
}

// ------------------------------------------------------------------------ the parameter section

// Reads one parameter's type, dimensions and values from `at`, inside [at, end).
core::Result<void> read_values(Reader& r, std::size_t at, std::size_t end, C3dParameter& p) {
  const C3dBytes& in = r.in;
  const auto where = [&](std::size_t o, std::string what) {
    return c3d_error(r.name, o, fmt::format("parameter {}:{}: {}", p.group, p.name, what));
  };
  if (at + 2 > end) return where(at, "its entry ends before its type and dimensions");
  const int type = in.i8(at);
  if (type != -1 && type != 1 && type != 2 && type != 4)
    return where(at, fmt::format("unknown type {} (-1 char, 1 byte, 2 integer, 4 float)", type));
  p.type = static_cast<C3dType>(type);
  const std::size_t dims = in.u8(at + 1);
  if (at + 2 + dims > end) return where(at + 1, "its entry ends inside its dimensions");
  std::size_t count = 1;
  for (std::size_t d = 0; d < dims; ++d) {
    p.dimensions.push_back(in.u8(at + 2 + d));
    count *= static_cast<std::size_t>(p.dimensions.back());
  }
  const std::size_t size = static_cast<std::size_t>(std::abs(type));
  const std::size_t data = at + 2 + dims;
  if (count > (end - data) / size) {
    const std::size_t file_end = in.bytes.size();
    if (count > (file_end - data) / size)
      return where(
          data, fmt::format("{} values of {} bytes run past the end of the file ({} bytes)", count,
                            size, file_end));
    r.file.warnings.push_back(fmt::format(
        "byte {}: parameter {}: {} values of {} bytes run past its entry's end at byte {}; read "
        "from the bytes that follow",
        data, p.name, count, size, end));
    end = data + count * size;
  }
  if (p.type == C3dType::kChar) {
    p.chars.assign(reinterpret_cast<const char*>(in.bytes.data() + data), count);
  } else {
    p.numbers.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
      const std::size_t o = data + i * size;
      p.numbers[i] = p.type == C3dType::kByte    ? in.i8(o)
                     : p.type == C3dType::kInt16 ? in.i16(o)
                                                 : static_cast<double>(in.f32(o));
    }
  }
  // The description, where the entry holds it (some writers leave its length byte out).
  const std::size_t desc = data + count * size;
  if (desc < end) {
    const std::size_t length = in.u8(desc);
    if (desc + 1 + length <= end)
      p.description = detail::trim_c3d_text(
          std::string_view(reinterpret_cast<const char*>(in.bytes.data() + desc + 1), length));
  }
  return core::ok();
}

core::Result<void> read_parameters(Reader& r) {
  const C3dBytes& in = r.in;
  const std::size_t start = (static_cast<std::size_t>(r.header.parameter_block) - 1) * kC3dBlock;
  const std::size_t file_end = in.bytes.size();
  std::vector<std::pair<int, C3dParameter>> pending;  // group id, parameter
  std::size_t o = start + 4;
  while (in.has(o, 2)) {
    const int name_length = in.i8(o);
    const int id = in.i8(o + 1);
    if (name_length == 0 || id == 0) break;  // the end of the section
    const std::size_t length = static_cast<std::size_t>(std::abs(name_length));
    if (!in.has(o + 2, length + 2))
      return c3d_error(r.name, o, "the file ends inside a parameter entry's name");
    std::string entry_name(reinterpret_cast<const char*>(in.bytes.data() + o + 2), length);
    const std::size_t field = o + 2 + length;
    const int next = in.i16(field);
    if (next < 0)
      return c3d_error(
          r.name, field,
          fmt::format("entry '{}' points {} bytes back to its next entry", entry_name, -next));
    const std::size_t end = next == 0 ? file_end : field + static_cast<std::size_t>(next);
    if (end > file_end)
      return c3d_error(r.name, field,
                       fmt::format("entry '{}' says its next entry is at byte {}, past the end "
                                   "of the file ({} bytes)",
                                   entry_name, end, file_end));
    if (end < field + 2)
      return c3d_error(r.name, field,
                       fmt::format("entry '{}' has an offset of {} to its next entry, shorter "
                                   "than the offset itself",
                                   entry_name, next));
    if (id < 0) {
      C3dGroup g{.id = -id, .name = std::move(entry_name), .locked = name_length < 0};
      if (field + 2 < end) {
        const std::size_t dl = in.u8(field + 2);
        if (field + 3 + dl <= end)
          g.description = detail::trim_c3d_text(
              std::string_view(reinterpret_cast<const char*>(in.bytes.data() + field + 3), dl));
      }
      r.file.groups.push_back(std::move(g));
    } else {
      C3dParameter p{.name = std::move(entry_name), .locked = name_length < 0};
      p.group = fmt::format("#{}", id);
      if (auto v = read_values(r, field + 2, end, p); !v) return v.error();
      pending.emplace_back(id, std::move(p));
    }
    if (next == 0) break;
    o = end;
  }
  for (auto& [id, p] : pending) {
    const auto g = std::find_if(r.file.groups.begin(), r.file.groups.end(),
                                [id = id](const C3dGroup& x) { return x.id == id; });
    const bool known = g != r.file.groups.end();
    // A parameter of an undeclared group keeps it (and is written back with it).
    p.group = known ? g->name : fmt::format("GROUP{}", id);
    if (!known) {
      r.file.groups.push_back({.id = id, .name = p.group});
      r.file.warnings.push_back(fmt::format(
          "the file does not declare group {}; its parameters are kept under {}", id, p.group));
    }
    r.file.parameters.push_back(std::move(p));
  }
  return core::ok();
}

}  // namespace

namespace detail {

core::Result<C3dDataLayout> parse_c3d_metadata(std::span<const std::uint8_t> bytes,
                                               std::string_view name, const C3dReadOptions& options,
                                               C3dFile& file) {
  auto processor = processor_of(bytes, name);
  if (!processor) return processor.error();
  Reader r{.name = name, .in = {.bytes = bytes, .processor = *processor}, .file = {}, .header = {}};
  r.file.processor = *processor;
  read_header(r);
  if (auto p = read_parameters(r); !p) return p.error();
  if (auto m = derive_metadata(r.file, r.header, name); !m) return m.error();
  auto layout = c3d_data_layout(r.file, r.header, bytes, name, options);
  if (!layout) return layout.error();
  file = std::move(r.file);
  return layout;
}

}  // namespace detail

core::Result<C3dFile> parse_c3d(std::span<const std::uint8_t> bytes, std::string_view name,
                                const C3dReadOptions& options) {
  C3dFile file;
  auto layout = detail::parse_c3d_metadata(bytes, name, options, file);
  if (!layout) return layout.error();
  detail::read_c3d_data(file, *layout, bytes);
  return file;
}

}  // namespace kinema::io
