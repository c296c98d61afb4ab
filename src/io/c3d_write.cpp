// Writing C3D (Intel byte order): the parameters brought in line with the data, the parameter
// section, the header block and the data section.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "c3d_bytes.hpp"
#include "c3d_detail.hpp"

#include "kinema/core/file.hpp"
#include "kinema/io/c3d.hpp"

namespace kinema::io {
namespace {

using detail::kC3dBlock;

core::Error invalid(std::string message) { return core::invalid_argument(std::move(message)); }

// A little-endian byte buffer.
struct Out {
  std::string bytes;
  void u8(unsigned v) { bytes.push_back(static_cast<char>(v & 0xff)); }
  void i8(int v) { u8(static_cast<unsigned>(v) & 0xff); }
  void u16(unsigned v) {
    u8(v);
    u8(v >> 8);
  }
  void i16(int v) { u16(static_cast<unsigned>(v) & 0xffff); }
  void f32(float v) {
    std::uint32_t b = 0;
    std::memcpy(&b, &v, 4);
    u16(b & 0xffff);
    u16(b >> 16);
  }
  void text(std::string_view s) { bytes.append(s); }
  void pad_to_block() { bytes.resize((bytes.size() + kC3dBlock - 1) / kC3dBlock * kC3dBlock); }
};

// The int16 that stores v: 32,768–65,535 wrap to negative (read back unsigned as counts).
int int16_of(double v) {
  if (v >= 32768.0 && v <= 65535.0) return static_cast<int>(v) - 65536;
  return static_cast<int>(std::clamp(std::round(v), -32768.0, 32767.0));
}

// -------------------------------------------------------------- parameters in line with the data

struct Parameters {
  C3dFile meta;  // groups and parameters only

  C3dParameter* find(std::string_view group, std::string_view name) {
    return const_cast<C3dParameter*>(meta.find(group, name));
  }
  std::string group(std::string_view name) {
    for (const auto& g : meta.groups)
      if (g.name == name) return g.name;
    int id = 1;  // the smallest free group number (1–127; 0 when all are taken, refused later)
    while (id <= 127 && std::any_of(meta.groups.begin(), meta.groups.end(),
                                    [id](const C3dGroup& g) { return g.id == id; }))
      ++id;
    meta.groups.push_back({.id = id > 127 ? 0 : id, .name = std::string(name)});
    return std::string(name);
  }
  C3dParameter& add(std::string_view group_name, std::string_view name, C3dType type) {
    meta.parameters.push_back(
        {.group = group(group_name), .name = std::string(name), .type = type});
    return meta.parameters.back();
  }
  // One number: kept where it already holds `v`, set in place where it holds another, added
  // where absent.
  void number(std::string_view g, std::string_view n, C3dType type, double v) {
    C3dParameter* p = find(g, n);
    if (p == nullptr || p->type == C3dType::kChar || p->numbers.empty()) {
      if (p != nullptr) erase(*p);
      C3dParameter& q = add(g, n, type);
      q.numbers = {v};
      return;
    }
    if (p->type == C3dType::kByte && (v < -128.0 || v > 127.0)) p->type = C3dType::kInt16;
    p->numbers[0] = p->type == C3dType::kInt16   ? int16_of(v)
                    : p->type == C3dType::kFloat ? static_cast<double>(static_cast<float>(v))
                                                 : v;
  }
  // Numbers added where absent, as NAME, NAME2 … of 255 each.
  void numbers_if_absent(std::string_view g, std::string_view n, C3dType type,
                         const std::vector<double>& values) {
    if (values.empty() || find(g, n) != nullptr) return;
    for (std::size_t first = 0, k = 1; first < values.size(); first += 255, ++k) {
      const std::size_t count = std::min<std::size_t>(255, values.size() - first);
      C3dParameter& q = add(g, k == 1 ? std::string(n) : fmt::format("{}{}", n, k), type);
      q.numbers.assign(values.begin() + static_cast<std::ptrdiff_t>(first),
                       values.begin() + static_cast<std::ptrdiff_t>(first + count));
      q.dimensions = {static_cast<int>(count)};
    }
  }
  // A list of numbers: kept where equal, replaced (dimensions [n]) otherwise.
  void numbers(std::string_view g, std::string_view n, C3dType type,
               const std::vector<double>& values) {
    C3dParameter* p = find(g, n);
    if (p != nullptr && p->type != C3dType::kChar && p->numbers.size() >= values.size() &&
        std::equal(values.begin(), values.end(), p->numbers.begin()))
      return;
    if (p != nullptr) erase(*p);
    C3dParameter& q = add(g, n, type);
    q.numbers = values;
    q.dimensions = {static_cast<int>(values.size())};
  }
  // Strings (NAME, NAME2 … of 255 each): kept where they read back equal, replaced otherwise.
  void strings(std::string_view g, std::string_view n, const std::vector<std::string>& values) {
    if (detail::strings_of(meta, g, n, values.size()) == values &&
        (values.empty() || find(g, n) != nullptr))
      return;
    for (int k = 1;; ++k) {
      C3dParameter* p = find(g, k == 1 ? std::string(n) : fmt::format("{}{}", n, k));
      if (p == nullptr) break;
      erase(*p);
    }
    std::size_t width = 1;
    for (const auto& v : values) width = std::max(width, v.size());
    for (std::size_t first = 0, k = 1; first < values.size() || k == 1; first += 255, ++k) {
      const std::size_t count = std::min<std::size_t>(255, values.size() - first);
      C3dParameter& q = add(g, k == 1 ? std::string(n) : fmt::format("{}{}", n, k), C3dType::kChar);
      q.dimensions = {static_cast<int>(width), static_cast<int>(count)};
      for (std::size_t i = 0; i < count; ++i) {
        std::string v = values[first + i];
        v.resize(width, ' ');
        q.chars += v;
      }
    }
  }
  void erase(const C3dParameter& p) {
    meta.parameters.erase(meta.parameters.begin() + (&p - meta.parameters.data()));
  }
};

bool events_fit_the_header(const C3dFile& f) {
  if (f.events.size() > 18) return false;
  return std::all_of(f.events.begin(), f.events.end(), [](const C3dEvent& e) {
    return e.label.size() <= 4 && e.context.empty() && e.description.empty();
  });
}

Parameters parameters_for(const C3dFile& f, double scale) {
  Parameters p;
  p.meta.groups = f.groups;
  p.meta.parameters = f.parameters;
  const double frames = static_cast<double>(f.frame_count);
  p.number("POINT", "USED", C3dType::kInt16, static_cast<double>(f.point_count()));
  // POINT:SCALE is kept where its sign agrees with the storage (files may disagree with their
  // header about its magnitude; the header's scale is the one the data use).
  if (const C3dParameter* s = p.find("POINT", "SCALE");
      s == nullptr || s->numbers.empty() || (s->numbers[0] < 0.0) != (scale < 0.0))
    p.number("POINT", "SCALE", C3dType::kFloat, scale);
  p.number("POINT", "RATE", C3dType::kFloat, f.point_rate_hz);
  p.number("POINT", "DATA_START", C3dType::kInt16, 0.0);  // set once the section's size is known
  // POINT:FRAMES says the frame count (65,535 at most; TRIAL holds more, below), also where the
  // file announced another.
  if (const C3dParameter* n = p.find("POINT", "FRAMES");
      n == nullptr || static_cast<double>(n->count_value()) != std::min(frames, 65535.0))
    p.number("POINT", "FRAMES", C3dType::kInt16, std::min(frames, 65535.0));
  p.strings("POINT", "LABELS", f.point_labels);
  p.strings("POINT", "DESCRIPTIONS", f.point_descriptions);
  p.strings("POINT", "UNITS", {f.point_units});
  const std::size_t channels = f.analog_count();
  p.number("ANALOG", "USED", C3dType::kInt16, static_cast<double>(channels));
  p.number("ANALOG", "RATE", C3dType::kFloat, f.analog_rate_hz);
  if (p.find("ANALOG", "GEN_SCALE") == nullptr)
    p.number("ANALOG", "GEN_SCALE", C3dType::kFloat, 1.0);
  const auto scaling = detail::analog_scaling_of(p.meta, channels);
  p.numbers_if_absent("ANALOG", "SCALE", C3dType::kFloat, scaling.scale);
  p.numbers_if_absent("ANALOG", "OFFSET", C3dType::kInt16, scaling.offset);
  p.strings("ANALOG", "LABELS", f.analog_labels);
  p.strings("ANALOG", "DESCRIPTIONS", f.analog_descriptions);
  p.strings("ANALOG", "UNITS", f.analog_units);
  if (p.find("FORCE_PLATFORM", "USED") == nullptr)
    p.number("FORCE_PLATFORM", "USED", C3dType::kInt16, 0.0);
  if (f.frame_count > 65535) {
    const auto first = static_cast<std::size_t>(std::max(1, f.first_frame));
    const std::size_t last = first + f.frame_count - 1;
    const auto words = [](std::size_t v) {
      return std::vector<double>{static_cast<double>(int16_of(static_cast<double>(v & 0xffff))),
                                 static_cast<double>(int16_of(static_cast<double>(v >> 16)))};
    };
    p.numbers("TRIAL", "ACTUAL_START_FIELD", C3dType::kInt16, words(first));
    p.numbers("TRIAL", "ACTUAL_END_FIELD", C3dType::kInt16, words(last));
  }
  // The ROTATION group describes the rotation section (its DATA_START is set once the data
  // section's size is known); a group whose bodies were removed says 0.
  const C3dRotations& rotations = f.rotations;
  if (rotations.count() > 0 || p.find("ROTATION", "USED") != nullptr)
    p.number("ROTATION", "USED", C3dType::kInt16, static_cast<double>(rotations.count()));
  if (rotations.count() > 0) {
    p.number("ROTATION", "DATA_START", C3dType::kInt16, 0.0);
    p.number("ROTATION", "RATIO", C3dType::kInt16, static_cast<double>(rotations.ratio));
    p.number("ROTATION", "RATE", C3dType::kFloat, rotations.rate_hz);
    p.strings("ROTATION", "LABELS", rotations.labels);
    p.strings("ROTATION", "DESCRIPTIONS", rotations.descriptions);
  }
  if (!events_fit_the_header(f) && p.find("EVENT", "USED") == nullptr &&
      p.find("EVENTS", "USED") == nullptr) {
    std::vector<std::string> labels, contexts, descriptions;
    std::vector<double> times;
    for (const auto& e : f.events) {
      labels.push_back(e.label);
      contexts.push_back(e.context);
      descriptions.push_back(e.description);
      times.push_back(std::floor(e.time_s / 60.0));
      times.push_back(e.time_s - 60.0 * std::floor(e.time_s / 60.0));
    }
    p.number("EVENT", "USED", C3dType::kInt16, static_cast<double>(f.events.size()));
    p.strings("EVENT", "LABELS", labels);
    p.strings("EVENT", "CONTEXTS", contexts);
    p.strings("EVENT", "DESCRIPTIONS", descriptions);
    C3dParameter& t = p.add("EVENT", "TIMES", C3dType::kFloat);
    t.numbers = times;
    t.dimensions = {2, static_cast<int>(f.events.size())};
  }
  return p;
}

// ---------------------------------------------------------------------- the parameter section

core::Result<void> write_entry_name(Out& out, const std::string& name, bool locked, int id) {
  if (name.empty() || name.size() > 127)
    return invalid(fmt::format("C3D names are 1–127 characters; '{}' is not", name));
  out.i8(locked ? -static_cast<int>(name.size()) : static_cast<int>(name.size()));
  out.i8(id);
  out.text(name);
  return core::ok();
}

core::Result<void> write_parameter(Out& out, const C3dParameter& p, int group_id) {
  if (auto n = write_entry_name(out, p.name, p.locked, group_id); !n) return n.error();
  Out body;
  body.i8(static_cast<int>(p.type));
  if (p.dimensions.size() > 7)
    return invalid(fmt::format("parameter {}:{} has {} dimensions; C3D allows 7", p.group, p.name,
                               p.dimensions.size()));
  body.u8(static_cast<unsigned>(p.dimensions.size()));
  for (int d : p.dimensions) {
    if (d < 0 || d > 255)
      return invalid(
          fmt::format("parameter {}:{}: a dimension of {} (C3D allows 0–255)", p.group, p.name, d));
    body.u8(static_cast<unsigned>(d));
  }
  const std::size_t count = p.count();
  if (p.type == C3dType::kChar) {
    std::string chars = p.chars;
    chars.resize(count, ' ');
    body.text(chars);
  } else {
    if (p.numbers.size() != count)
      return invalid(fmt::format("parameter {}:{} holds {} numbers for dimensions of {}", p.group,
                                 p.name, p.numbers.size(), count));
    for (double v : p.numbers) {
      if (p.type == C3dType::kByte)
        body.i8(static_cast<int>(std::clamp(std::round(v), -128.0, 127.0)));
      else if (p.type == C3dType::kInt16)
        body.i16(int16_of(v));
      else
        body.f32(static_cast<float>(v));
    }
  }
  const std::string description = p.description.substr(0, 255);
  body.u8(static_cast<unsigned>(description.size()));
  body.text(description);
  if (body.bytes.size() + 2 > 32767)
    return invalid(fmt::format("parameter {}:{} takes {} bytes; a C3D entry holds 32,767", p.group,
                               p.name, body.bytes.size() + 2));
  out.i16(static_cast<int>(body.bytes.size() + 2));
  out.text(body.bytes);
  return core::ok();
}

core::Result<std::string> parameter_section(const Parameters& p, std::size_t data_block,
                                            std::size_t rotation_block) {
  Out out;
  out.u8(1);
  out.u8(detail::kC3dKey);
  out.u8(0);  // the block count, set below
  out.u8(detail::kC3dIntelCode);
  for (const auto& g : p.meta.groups) {
    if (g.id < 1 || g.id > 127)
      return invalid(
          fmt::format("group {} has the number {}; C3D numbers groups 1–127", g.name, g.id));
    if (auto n = write_entry_name(out, g.name, g.locked, -g.id); !n) return n.error();
    const std::string description = g.description.substr(0, 255);
    out.i16(static_cast<int>(3 + description.size()));
    out.u8(static_cast<unsigned>(description.size()));
    out.text(description);
  }
  const C3dParameter* data_start = p.meta.find("POINT", "DATA_START");
  const C3dParameter* rotation_start = p.meta.find("ROTATION", "DATA_START");
  for (const auto& q : p.meta.parameters) {
    const auto g = std::find_if(p.meta.groups.begin(), p.meta.groups.end(),
                                [&](const C3dGroup& x) { return x.name == q.group; });
    if (g == p.meta.groups.end())
      return invalid(
          fmt::format("parameter {}:{} names a group the file does not hold", q.group, q.name));
    // ROTATION:DATA_START is kept as it is in a file without rotations (rotation_block 0).
    if (&q != data_start && (&q != rotation_start || rotation_block == 0 || q.numbers.empty())) {
      if (auto w = write_parameter(out, q, g->id); !w) return w.error();
      continue;
    }
    C3dParameter copy = q;
    const std::size_t block = &q == data_start ? data_block : rotation_block;
    copy.numbers[0] = static_cast<double>(int16_of(static_cast<double>(block)));
    if (auto w = write_parameter(out, copy, g->id); !w) return w.error();
  }
  out.u8(0);  // the end: a zero name length
  out.u8(0);
  out.pad_to_block();
  const std::size_t blocks = out.bytes.size() / kC3dBlock;
  if (blocks > 255)
    return invalid(fmt::format("the parameters take {} blocks; a C3D file holds 255", blocks));
  out.bytes[2] = static_cast<char>(blocks);
  return std::move(out.bytes);
}

// ---------------------------------------------------------------------- the header and the data

void write_header(Out& out, const C3dFile& f, double scale, std::size_t data_block) {
  out.bytes.assign(kC3dBlock, '\0');
  Out h;
  h.u8(2);
  h.u8(detail::kC3dKey);
  h.u16(static_cast<unsigned>(f.point_count()));
  h.u16(static_cast<unsigned>(f.analog_count() *
                              static_cast<std::size_t>(f.analog_samples_per_frame)));
  const auto first = static_cast<std::size_t>(std::clamp(f.first_frame, 1, 65535));
  h.u16(static_cast<unsigned>(first));
  h.u16(static_cast<unsigned>(std::min<std::size_t>(first + f.frame_count - 1, 65535)));
  h.u16(static_cast<unsigned>(std::clamp(f.max_interpolation_gap, 0, 65535)));
  h.f32(static_cast<float>(scale));
  h.u16(static_cast<unsigned>(data_block));
  h.u16(static_cast<unsigned>(f.analog_samples_per_frame));
  h.f32(static_cast<float>(f.point_rate_hz));
  std::memcpy(out.bytes.data(), h.bytes.data(), h.bytes.size());
  // Events: 4-character labels (word 150 = 12345), count, times, flags, labels.
  const std::size_t n = std::min<std::size_t>(f.events.size(), 18);
  Out e;
  e.u16(12345);
  e.u16(static_cast<unsigned>(n));
  std::memcpy(out.bytes.data() + 298, e.bytes.data(), 4);
  for (std::size_t i = 0; i < n; ++i) {
    Out t;
    t.f32(static_cast<float>(f.events[i].time_s));
    std::memcpy(out.bytes.data() + 304 + 4 * i, t.bytes.data(), 4);
    out.bytes[376 + i] = static_cast<char>(f.events[i].display_flag);
    std::string label = f.events[i].label.substr(0, 4);
    label.resize(4, ' ');
    std::memcpy(out.bytes.data() + 396 + 4 * i, label.data(), 4);
  }
}

core::Result<void> check_sizes(const C3dFile& f) {
  const std::size_t samples = f.frame_count * f.point_count();
  if (f.points.size() != samples || f.residuals.size() != samples ||
      f.camera_masks.size() != samples)
    return invalid(
        fmt::format("a C3D file of {} frames × {} points needs {} points, residuals "
                    "and camera masks; it holds {}, {} and {}",
                    f.frame_count, f.point_count(), samples, f.points.size(), f.residuals.size(),
                    f.camera_masks.size()));
  if (f.analog_samples_per_frame < 0 ||
      f.analog.size() !=
          f.frame_count * f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame))
    return invalid(fmt::format("{} analog values do not fill {} frames × {} samples × {} channels",
                               f.analog.size(), f.frame_count, f.analog_samples_per_frame,
                               f.analog_count()));
  if (f.point_descriptions.size() != f.point_count() ||
      f.analog_descriptions.size() != f.analog_count() || f.analog_units.size() != f.analog_count())
    return invalid("C3D point and analog descriptions and units must have one entry per label");
  if (!(f.point_rate_hz > 0.0) || !std::isfinite(f.point_rate_hz))
    return invalid(fmt::format("the C3D point rate {} Hz is not positive", f.point_rate_hz));
  const C3dRotations& r = f.rotations;
  if (r.count() > 0) {
    if (r.ratio < 1 || r.ratio > 32767)
      return invalid(fmt::format("C3D rotations need 1–32,767 samples per frame, not {}", r.ratio));
    const std::size_t n = f.frame_count * static_cast<std::size_t>(r.ratio) * r.count();
    if (r.transforms.size() != n || r.reliabilities.size() != n ||
        r.descriptions.size() != r.count())
      return invalid(
          fmt::format("C3D rotations of {} frames × {} samples × {} bodies need {} transforms and "
                      "reliabilities and one description per label; they hold {}, {} and {}",
                      f.frame_count, r.ratio, r.count(), n, r.transforms.size(),
                      r.reliabilities.size(), r.descriptions.size()));
  }
  return core::ok();
}

// The scale as the file stores it (a float), so that quantising with it is what readers undo.
double integer_scale(const C3dFile& f) {
  double scale = f.point_scale;
  if (!(scale > 0.0)) {
    double largest = 0.0;
    for (const auto& p : f.points)
      if (!std::isnan(p.x())) largest = std::max(largest, p.cwiseAbs().maxCoeff());
    scale = std::max(largest / 32000.0, 1e-6);
  }
  return static_cast<double>(static_cast<float>(scale));
}

core::Result<void> write_data(Out& out, const C3dFile& f, double scale, bool integer,
                              const C3dAnalogScaling& analog) {
  const std::size_t points = f.point_count();
  const std::size_t values =
      f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame);
  const double residual_unit = std::abs(scale);
  if (points == 0 && values == 0) return core::ok();  // frames without data
  for (std::size_t frame = 0; frame < f.frame_count; ++frame) {
    for (std::size_t i = 0; i < points; ++i) {
      const std::size_t k = frame * points + i;
      const math::Vec3& p = f.points[k];
      const bool valid = !p.hasNaN() && f.residuals[k] >= 0.0f;
      const int residual =
          valid
              ? static_cast<int>(std::clamp(std::round(f.residuals[k] / residual_unit), 0.0, 255.0))
              : 0;
      const int word = valid ? ((f.camera_masks[k] & 0x7f) << 8) | residual : -1;
      if (integer) {
        for (int a = 0; a < 3; ++a) {
          const double v = valid ? std::round(p[a] / scale) : 0.0;
          if (std::abs(v) > 32767.0)
            return invalid(
                fmt::format("point {} at frame {} ({}) is outside the 16-bit range of "
                            "integer C3D at scale {}; write float",
                            i, frame, p[a], scale));
          out.i16(static_cast<int>(v));
        }
        out.i16(word);
      } else {
        for (int a = 0; a < 3; ++a) out.f32(valid ? static_cast<float>(p[a]) : 0.0f);
        out.f32(static_cast<float>(word));
      }
    }
    for (std::size_t v = 0; v < values; ++v) {
      const std::size_t c = v % f.analog_count();
      const double factor = analog.scale[c] * analog.gen_scale;
      const double raw = f.analog[frame * values + v] / factor + analog.offset[c];
      if (integer) {
        const double r = std::round(raw);
        if (analog.unsigned_samples)
          out.u16(static_cast<unsigned>(std::clamp(r, 0.0, 65535.0)));
        else
          out.i16(static_cast<int>(std::clamp(r, -32768.0, 32767.0)));
      } else {
        out.f32(static_cast<float>(raw));
      }
    }
  }
  out.pad_to_block();
  return core::ok();
}

// The bytes the data section takes (whole blocks): frames × their points and analog values.
std::size_t data_bytes(const C3dFile& f, bool integer) {
  const std::size_t values =
      4 * f.point_count() + f.analog_count() * static_cast<std::size_t>(f.analog_samples_per_frame);
  const std::size_t bytes = f.frame_count * values * (integer ? 2 : 4);
  return (bytes + kC3dBlock - 1) / kC3dBlock * kC3dBlock;
}

// The ROTATION section: per sample and body the 16 values column by column, then the
// reliability, as floats.
void write_rotations(Out& out, const C3dRotations& r) {
  for (std::size_t i = 0; i < r.transforms.size(); ++i) {
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row) out.f32(static_cast<float>(r.transforms[i](row, c)));
    out.f32(r.reliabilities[i]);
  }
  out.pad_to_block();
}

}  // namespace

core::Result<std::string> format_c3d(const C3dFile& file, const C3dWriteOptions& options) {
  if (auto s = check_sizes(file); !s) return s.error();
  const bool integer = options.storage == C3dStorage::kInteger;
  const double scale =
      integer
          ? integer_scale(file)
          : -std::abs(file.point_scale != 0.0 && std::isfinite(file.point_scale) ? file.point_scale
                                                                                 : 1.0);
  const Parameters parameters = parameters_for(file, scale);
  const auto analog = detail::analog_scaling_of(parameters.meta, file.analog_count());
  for (std::size_t c = 0; c < file.analog_count(); ++c)
    if (analog.scale[c] * analog.gen_scale == 0.0 || !std::isfinite(analog.scale[c]))
      return invalid(fmt::format("analog channel {} ('{}') has a SCALE · GEN_SCALE of 0", c + 1,
                                 file.analog_labels[c]));
  auto section = parameter_section(parameters, 0, 0);
  if (!section) return section.error();
  const std::size_t data_block = 2 + section->size() / kC3dBlock;
  const std::size_t rotation_block =
      file.rotations.count() > 0 ? data_block + data_bytes(file, integer) / kC3dBlock : 0;
  section = parameter_section(parameters, data_block, rotation_block);
  if (!section) return section.error();
  Out out;
  write_header(out, file, scale, data_block);
  out.text(*section);
  if (auto d = write_data(out, file, scale, integer, analog); !d) return d.error();
  if (file.rotations.count() > 0) {
    if (rotation_block > 65535)
      return invalid(
          fmt::format("the rotations would start at block {}; C3D's 16-bit "
                      "ROTATION:DATA_START reaches block 65,535",
                      rotation_block));
    write_rotations(out, file.rotations);
  }
  return std::move(out.bytes);
}

core::Result<void> write_c3d(const std::filesystem::path& path, const C3dFile& file,
                             const C3dWriteOptions& options) {
  auto bytes = format_c3d(file, options);
  if (!bytes) return bytes.error();
  return core::write_file_atomic(path, *bytes);
}

C3dFile c3d_of(const mocap::MarkerTrajectories& t, std::string_view units) {
  C3dFile f;
  f.point_rate_hz = t.frame_rate;
  f.point_units = std::string(units);
  f.point_labels = t.markers;
  f.point_descriptions.assign(t.markers.size(), "");
  f.frame_count = t.frame_count();
  const double per_metre = 1.0 / c3d_unit_scale(units);
  f.points.reserve(t.positions.size());
  for (const auto& p : t.positions) f.points.push_back(p * per_metre);
  f.residuals.assign(f.points.size(), 0.0f);
  for (std::size_t i = 0; i < f.points.size(); ++i)
    if (f.points[i].hasNaN()) f.residuals[i] = -1.0f;
  f.camera_masks.assign(f.points.size(), 0);
  f.analog_rate_hz = t.frame_rate;
  return f;
}

}  // namespace kinema::io
