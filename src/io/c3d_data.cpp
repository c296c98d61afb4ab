// Reading C3D, continued: what the parameters say about the data (labels, units, rates, analog
// scaling, events, force platforms), the frame count, and the data section itself.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "c3d_bytes.hpp"
#include "c3d_decode.hpp"
#include "c3d_detail.hpp"

#include "kinema/io/c3d.hpp"

namespace kinema::io {
namespace detail {

// The strings of GROUP:NAME, NAME2, NAME3 … concatenated (how files hold more than 255 labels),
// cut or padded with "" to `count`.
std::vector<std::string> strings_of(const C3dFile& f, std::string_view group, std::string_view name,
                                    std::size_t count) {
  std::vector<std::string> out;
  for (int k = 1; out.size() < count; ++k) {
    const std::string n = k == 1 ? std::string(name) : fmt::format("{}{}", name, k);
    const C3dParameter* p = f.find(group, n);
    if (p == nullptr || p->type != C3dType::kChar) break;
    for (auto& s : p->strings()) out.push_back(std::move(s));
  }
  out.resize(count);
  return out;
}

// The numbers of GROUP:NAME, NAME2 … concatenated, cut or padded with `fill` to `count`.
std::vector<double> numbers_of(const C3dFile& f, std::string_view group, std::string_view name,
                               std::size_t count, double fill) {
  std::vector<double> out;
  for (int k = 1; out.size() < count; ++k) {
    const std::string n = k == 1 ? std::string(name) : fmt::format("{}{}", name, k);
    const C3dParameter* p = f.find(group, n);
    if (p == nullptr || p->type == C3dType::kChar) break;
    out.insert(out.end(), p->numbers.begin(), p->numbers.end());
  }
  out.resize(count, fill);
  return out;
}

C3dAnalogScaling analog_scaling_of(const C3dFile& f, std::size_t channels) {
  C3dAnalogScaling s;
  s.scale = numbers_of(f, "ANALOG", "SCALE", channels, 1.0);
  // OFFSET is taken as its magnitude, as ezc3d does: writers store an unsigned 32,768 as the
  // int16 −32,768 (also in files that declare SIGNED).
  s.offset = numbers_of(f, "ANALOG", "OFFSET", channels, 0.0);
  for (double& o : s.offset) o = std::abs(o);
  const C3dParameter* gen = f.find("ANALOG", "GEN_SCALE");
  s.gen_scale = gen != nullptr && !gen->numbers.empty() && std::isfinite(gen->numbers[0])
                    ? gen->numbers[0]
                    : 1.0;
  s.unsigned_samples = strings_of(f, "ANALOG", "FORMAT", 1)[0].starts_with("UNSIGNED");
  return s;
}

namespace {

double first_number(const C3dFile& f, std::string_view group, std::string_view name,
                    double fallback) {
  const C3dParameter* p = f.find(group, name);
  return p != nullptr && !p->numbers.empty() && std::isfinite(p->numbers[0]) ? p->numbers[0]
                                                                             : fallback;
}

// The EVENT group (or EVENTS, as BKIN writes it) wins over the header's table.
void read_events(C3dFile& f, const C3dHeader& h) {
  std::string_view group = f.find("EVENT", "USED") != nullptr ? "EVENT" : "EVENTS";
  const C3dParameter* used = f.find(group, "USED");
  const std::size_t n = used != nullptr ? static_cast<std::size_t>(used->count_value()) : 0;
  const C3dParameter* times = f.find(group, "TIMES");
  if (n == 0 || times == nullptr || times->numbers.size() < 2 * n) {
    f.events = h.events;
    return;
  }
  const auto labels = strings_of(f, group, "LABELS", n);
  const auto contexts = strings_of(f, group, "CONTEXTS", n);
  const auto descriptions = strings_of(f, group, "DESCRIPTIONS", n);
  for (std::size_t i = 0; i < n; ++i)
    f.events.push_back({.label = labels[i],
                        .context = contexts[i],
                        .description = descriptions[i],
                        .time_s = 60.0 * times->numbers[2 * i] + times->numbers[2 * i + 1]});
}

void read_force_platforms(C3dFile& f) {
  const C3dParameter* used = f.find("FORCE_PLATFORM", "USED");
  const std::size_t n = used != nullptr ? static_cast<std::size_t>(used->count_value()) : 0;
  if (n == 0 || n > 255) return;
  const C3dParameter* type = f.find("FORCE_PLATFORM", "TYPE");
  const C3dParameter* corners = f.find("FORCE_PLATFORM", "CORNERS");
  const C3dParameter* origin = f.find("FORCE_PLATFORM", "ORIGIN");
  const C3dParameter* channel = f.find("FORCE_PLATFORM", "CHANNEL");
  const C3dParameter* cal = f.find("FORCE_PLATFORM", "CAL_MATRIX");
  const auto at = [](const C3dParameter* p, std::size_t i) {
    return p != nullptr && i < p->numbers.size() ? p->numbers[i] : 0.0;
  };
  for (std::size_t i = 0; i < n; ++i) {
    C3dForcePlatform fp;
    fp.type = static_cast<int>(type != nullptr ? type->count_value(i) : 0);
    for (std::size_t c = 0; c < 4; ++c)
      for (std::size_t k = 0; k < 3; ++k) fp.corners[c][k] = at(corners, k + 3 * (c + 4 * i));
    for (std::size_t k = 0; k < 3; ++k) fp.origin[k] = at(origin, k + 3 * i);
    if (channel != nullptr && !channel->dimensions.empty()) {
      const auto per = static_cast<std::size_t>(channel->dimensions[0]);
      for (std::size_t k = 0; k < per && (k + per * i) < channel->numbers.size(); ++k)
        fp.channels.push_back(static_cast<int>(channel->count_value(k + per * i)));
    }
    if (cal != nullptr && cal->dimensions.size() >= 2 && (fp.type == 3 || fp.type == 4)) {
      const auto a = static_cast<std::size_t>(cal->dimensions[0]);
      const auto b = static_cast<std::size_t>(cal->dimensions[1]);
      if ((i + 1) * a * b <= cal->numbers.size()) {
        fp.calibration.assign(cal->numbers.begin() + static_cast<std::ptrdiff_t>(i * a * b),
                              cal->numbers.begin() + static_cast<std::ptrdiff_t>((i + 1) * a * b));
        fp.calibration_stride = static_cast<int>(a);
      }
    }
    f.force_platforms.push_back(std::move(fp));
  }
}

}  // namespace

core::Result<void> derive_metadata(C3dFile& f, C3dHeader& h, std::string_view name) {
  f.storage = h.scale < 0.0f ? C3dStorage::kFloat : C3dStorage::kInteger;
  f.point_scale = static_cast<double>(h.scale);
  f.first_frame = static_cast<int>(h.first_frame);
  f.max_interpolation_gap = h.max_gap;
  f.point_rate_hz = std::isfinite(h.rate) && h.rate > 0.0f ? static_cast<double>(h.rate)
                                                           : first_number(f, "POINT", "RATE", 0.0);
  f.point_labels = strings_of(f, "POINT", "LABELS", h.points);
  f.point_descriptions = strings_of(f, "POINT", "DESCRIPTIONS", h.points);
  const auto units = strings_of(f, "POINT", "UNITS", 1);
  f.point_units = units[0].empty() ? "mm" : units[0];

  const std::size_t spf = h.analog_samples_per_frame;
  std::size_t channels = 0;
  if (spf > 0) {
    if (h.analog_values_per_frame % spf != 0)
      return c3d_error(name, 4,
                       fmt::format("the header's {} analog values per frame are not a multiple of "
                                   "its {} analog samples per frame",
                                   h.analog_values_per_frame, spf));
    channels = h.analog_values_per_frame / spf;
  }
  f.analog_samples_per_frame = static_cast<int>(spf);
  f.analog_labels = strings_of(f, "ANALOG", "LABELS", channels);
  f.analog_descriptions = strings_of(f, "ANALOG", "DESCRIPTIONS", channels);
  f.analog_units = strings_of(f, "ANALOG", "UNITS", channels);
  const double analog_rate = first_number(f, "ANALOG", "RATE", 0.0);
  f.analog_rate_hz = analog_rate > 0.0 ? analog_rate : f.point_rate_hz * static_cast<double>(spf);
  h.analog = analog_scaling_of(f, channels);

  read_events(f, h);
  read_force_platforms(f);
  return core::ok();
}

namespace {

// Large outputs are written once, front to back: on Linux, ask for transparent huge pages, so
// that first touching them costs fewer page faults (the faults of the fresh output memory, not
// the decoding, dominate reading a large file: 0.22 GB/s without, 0.33 GB/s with, on the CI
// machine; docs/PERFORMANCE.md).
template <class T>
void advise_huge_pages([[maybe_unused]] const std::vector<T>& v) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kPage = 4096;
  const std::size_t bytes = v.capacity() * sizeof(T);
  if (bytes < (std::size_t{8} << 20)) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kPage - 1) / kPage * kPage;
  const std::uintptr_t last = (begin + bytes) / kPage * kPage;
  if (last > first) madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#endif
}

// The 32-bit frame number of TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit words, the
// low one first), or 0.
std::size_t trial_field(const C3dFile& f, std::string_view name) {
  const C3dParameter* p = f.find("TRIAL", name);
  if (p == nullptr || p->type != C3dType::kInt16 || p->numbers.size() < 2) return 0;
  return static_cast<std::size_t>(p->count_value(0)) +
         65536 * static_cast<std::size_t>(p->count_value(1));
}

// The ROTATION group: USED bodies from block DATA_START, RATIO samples per frame (or RATE / the
// point rate), checked against the file's size and the value limit (`used` values so far).
core::Result<void> rotation_layout(C3dFile& f, const C3dHeader& h, std::size_t size,
                                   std::string_view name, std::size_t used,
                                   const C3dReadOptions& options, C3dDataLayout& l) {
  const C3dParameter* count = f.find("ROTATION", "USED");
  const std::size_t n = count != nullptr ? static_cast<std::size_t>(count->count_value()) : 0;
  if (n == 0) return core::ok();
  // The parameter section's first byte: parameters carry no offset of their own.
  const std::size_t section = (h.parameter_block - 1) * kC3dBlock;
  const C3dParameter* data_start = f.find("ROTATION", "DATA_START");
  const std::size_t block =
      data_start != nullptr ? static_cast<std::size_t>(data_start->count_value()) : 0;
  if (block == 0)
    return c3d_error(name, section,
                     fmt::format("ROTATION:USED is {} but ROTATION:DATA_START is absent or 0", n));
  std::size_t ratio = 0;
  if (const C3dParameter* r = f.find("ROTATION", "RATIO"); r != nullptr)
    ratio = static_cast<std::size_t>(r->count_value());
  const double rate = first_number(f, "ROTATION", "RATE", 0.0);
  if (ratio == 0 && rate > 0.0 && f.point_rate_hz > 0.0 && rate / f.point_rate_hz <= 65535.0)
    ratio = static_cast<std::size_t>(std::lround(rate / f.point_rate_hz));
  if (ratio == 0)
    return c3d_error(name, section,
                     "ROTATION:USED is positive but neither ROTATION:RATIO nor a ROTATION:RATE "
                     "of at least the point rate gives its samples per frame");
  const std::size_t per_frame = ratio * n * 17;
  if (l.frames > (options.max_values - std::min(used, options.max_values)) / per_frame)
    return c3d_error(name, 0,
                     fmt::format("{} frames of {} rotation values and {} other values exceed "
                                 "the reader's limit of {} values",
                                 l.frames, per_frame, used, options.max_values));
  const std::size_t start = (block - 1) * kC3dBlock;
  const std::size_t frame_bytes = per_frame * 4;
  const std::size_t available = start > size ? 0 : (size - start) / frame_bytes;
  if (start > size)
    return c3d_error(name, section,
                     fmt::format("the ROTATION data start at block {} (byte {}), past the end of "
                                 "the file ({} bytes)",
                                 block, start, size));
  if (l.frames > available)
    return c3d_error(name, start + available * frame_bytes,
                     fmt::format("the ROTATION data section holds {} complete frames of {} bytes; "
                                 "the file announces {}",
                                 available, frame_bytes, l.frames));
  l.rotation_start = start;
  l.rotations = n;
  l.rotation_ratio = ratio;
  f.rotations.labels = strings_of(f, "ROTATION", "LABELS", n);
  f.rotations.descriptions = strings_of(f, "ROTATION", "DESCRIPTIONS", n);
  f.rotations.ratio = static_cast<int>(ratio);
  f.rotations.rate_hz = rate > 0.0 ? rate : static_cast<double>(ratio) * f.point_rate_hz;
  return core::ok();
}

}  // namespace

core::Result<C3dDataLayout> c3d_data_layout(C3dFile& f, const C3dHeader& h,
                                            std::span<const std::uint8_t> bytes,
                                            std::string_view name, const C3dReadOptions& options) {
  std::size_t block = h.data_block;
  if (block == 0)
    if (const C3dParameter* p = f.find("POINT", "DATA_START"))
      block = static_cast<std::size_t>(p->count_value());
  if (block == 0) return c3d_error(name, 16, "the header and POINT:DATA_START name data block 0");
  const std::size_t start = (block - 1) * kC3dBlock;
  if (start > bytes.size())
    return c3d_error(name, 16,
                     fmt::format("the data section starts at block {} (byte {}), past the end of "
                                 "the file ({} bytes)",
                                 block, start, bytes.size()));
  C3dDataLayout l{.processor = f.processor,
                  .storage = f.storage,
                  .start = start,
                  .points = h.points,
                  .channels = f.analog_count(),
                  .samples_per_frame = h.analog_samples_per_frame};
  const std::size_t values = 4 * l.points + l.channels * l.samples_per_frame;
  l.frame_bytes = values * (f.storage == C3dStorage::kFloat ? 4 : 2);
  const std::size_t available = l.frame_bytes == 0 ? 0 : (bytes.size() - start) / l.frame_bytes;

  // The frame count: the header's (16 bits), unless TRIAL holds the 32-bit range, or the header
  // count wrapped and POINT:FRAMES (or the data) holds more.
  std::size_t frames =
      h.last_frame >= h.first_frame && h.first_frame > 0 ? h.last_frame - h.first_frame + 1 : 0;
  const std::size_t trial_start = trial_field(f, "ACTUAL_START_FIELD");
  const std::size_t trial_end = trial_field(f, "ACTUAL_END_FIELD");
  if (trial_start > 0 && trial_end >= trial_start) {
    frames = trial_end - trial_start + 1;
    f.first_frame = static_cast<int>(std::min<std::size_t>(trial_start, 1u << 30));
  } else if (const C3dParameter* p = f.find("POINT", "FRAMES");
             p != nullptr && h.last_frame == 65535) {
    // The header's 16-bit last frame is capped: POINT:FRAMES (a float in some writers) says more.
    const auto announced = static_cast<std::size_t>(p->count_value());
    if (announced > frames && announced <= available) frames = announced;
  }
  l.frames = frames;
  f.frame_count = frames;
  if (l.frame_bytes != 0) {
    if (frames > options.max_values / values)
      return c3d_error(name, 0,
                       fmt::format("{} frames of {} values exceed the reader's limit of {} values",
                                   frames, values, options.max_values));
    if (frames > available)
      return c3d_error(name, start + available * l.frame_bytes,
                       fmt::format("the data section holds {} complete frames of {} bytes; the "
                                   "file announces {}",
                                   available, l.frame_bytes, frames));
  }
  if (auto r = rotation_layout(f, h, bytes.size(), name, l.frame_bytes == 0 ? 0 : frames * values,
                               options, l);
      !r)
    return r.error();
  l.scale = f.storage == C3dStorage::kFloat ? 1.0 : static_cast<double>(h.scale);
  l.residual_scale = std::abs(static_cast<double>(h.scale));
  // (raw − offset) · SCALE · GEN_SCALE, the product taken once per channel.
  l.factor.resize(l.channels);
  for (std::size_t c = 0; c < l.channels; ++c) l.factor[c] = h.analog.scale[c] * h.analog.gen_scale;
  l.offset = h.analog.offset;
  l.offset.resize(l.channels);
  l.unsigned_samples = h.analog.unsigned_samples;
  return l;
}

void read_c3d_data(C3dFile& f, const C3dDataLayout& l, std::span<const std::uint8_t> bytes) {
  const std::size_t samples = l.frames * l.rotation_ratio;
  f.rotations.transforms.reserve(samples * l.rotations);
  f.rotations.reliabilities.reserve(samples * l.rotations);
  if (l.rotations > 0) {
    dispatch_c3d(l, [&]<C3dProcessor P, C3dStorage>() {
      decode_c3d_rotations<P>(l, bytes, 0, samples, 1.0, [&](const math::Mat4& m, float r) {
        f.rotations.transforms.push_back(m);
        f.rotations.reliabilities.push_back(r);
      });
    });
  }
  if (l.frame_bytes == 0) return;
  f.points.reserve(l.frames * l.points);
  f.residuals.reserve(l.frames * l.points);
  f.camera_masks.reserve(l.frames * l.points);
  f.analog.reserve(l.frames * l.channels * l.samples_per_frame);
  advise_huge_pages(f.points);
  advise_huge_pages(f.residuals);
  advise_huge_pages(f.camera_masks);
  advise_huge_pages(f.analog);
  // Appended to reserved vectors: resizing first would zero-fill them, which costs as much as
  // the decoding.
  auto& point = f.points;
  auto& residual = f.residuals;
  auto& mask = f.camera_masks;
  auto& analog = f.analog;
  dispatch_c3d(l, [&]<C3dProcessor P, C3dStorage S>() {
    decode_c3d_kernel<P, S, true, true>(
        l, bytes.data() + l.start, l.frames, 1.0,
        [&](const math::Vec3& p, float r, std::uint8_t m) {
          point.push_back(p);
          residual.push_back(r);
          mask.push_back(m);
        },
        [&](double a) { analog.push_back(a); });
  });
}

}  // namespace detail

core::Result<mocap::MarkerTrajectories> trajectories_of(const C3dFile& file,
                                                        const C3dTrajectoryOptions& options) {
  const double metres = c3d_unit_scale(file.point_units);
  if (metres == 0.0)
    return core::invalid_argument(
        fmt::format("unknown C3D point unit '{}' (mm, cm, m, in, ft)", file.point_units));
  if (!(file.point_rate_hz > 0.0) || !std::isfinite(file.point_rate_hz))
    return core::invalid_argument(
        fmt::format("the C3D point rate {} Hz is not positive", file.point_rate_hz));
  std::vector<std::string> names;
  std::unordered_map<std::string, int> seen;
  for (std::size_t i = 0; i < file.point_count(); ++i) {
    std::string n =
        file.point_labels[i].empty() ? fmt::format("point{}", i + 1) : file.point_labels[i];
    const int k = ++seen[n];
    if (k > 1) n = fmt::format("{}_{}", n, k);
    names.push_back(std::move(n));
  }
  auto t = mocap::make_trajectories(std::move(names), file.frame_count, file.point_rate_hz);
  for (std::size_t i = 0; i < file.points.size(); ++i) {
    const bool lost = options.origin_is_gap && file.points[i] == math::Vec3::Zero();
    t.positions[i] =
        lost ? math::Vec3(math::Vec3::Constant(std::numeric_limits<double>::quiet_NaN()))
             : math::Vec3(file.points[i] * metres);
  }
  return t;
}

}  // namespace kinema::io
