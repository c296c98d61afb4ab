#include "kinema/mocap/detect/detect.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "blob_moments.hpp"

#include "kinema/core/parallel.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace kinema::mocap {
namespace detail {

// A run of foreground pixels in one row, with its running sums; `parent` links it into the
// union-find forest of its component.
struct Run {
  int y = 0;
  int x0 = 0;
  int x1 = 0;  // inclusive
  int parent = 0;
  std::int64_t weight = 0, wx = 0, wxx = 0;
  int peak = 0;
};

// One pixel of a merged component, for the two-centre split.
struct Sample {
  double x, y, w;
  int value;
};

// What a DetectScratch holds.
struct DetectBuffers {
  std::vector<Run> runs;
  std::vector<int> component;  // per run: its component's index in `blobs`, or −1
  std::vector<Moments> blobs;
  std::vector<Sample> samples;  // the split's pixels
  std::vector<int> side;        // the split's assignment of each sample
};

DetectBuffers& buffers_of(DetectScratch& scratch) {
  KINEMA_ASSERT(scratch.buffers_ != nullptr,
                "detect_markers: the scratch was moved from (make one with make_detect_scratch)");
  return *scratch.buffers_;
}

}  // namespace detail

namespace {

using detail::add_pixel;
using detail::DetectBuffers;
using detail::Moments;
using detail::Run;
using detail::Sample;
using detail::to_detection;

// Per-row foreground levels: one number for the whole image, or one per pixel.
struct FixedLevel {
  int level;
};
// Per-pixel levels of one row, and per 64-pixel chunk the lowest of them: a chunk none of whose
// pixels exceeds its floor has no foreground, so most chunks are tested without reading the levels.
struct PixelLevels {
  const std::uint8_t* levels;
  const std::uint8_t* floors;
};

// True when any of the 64 bytes at `pixels` exceeds its level. Saturating subtraction is zero
// exactly where pixel ≤ level, so OR-ing four of them tests 64 bytes with one branch.
template <class Pixel>
inline bool any_above(const Pixel* pixels, const FixedLevel& level) noexcept {
#if defined(__SSE2__)
  const auto* p = reinterpret_cast<const __m128i*>(pixels);
  __m128i any;
  if constexpr (sizeof(Pixel) == 1) {
    const __m128i t = _mm_set1_epi8(static_cast<char>(static_cast<std::uint8_t>(level.level)));
    any = _mm_or_si128(_mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p), t),
                                    _mm_subs_epu8(_mm_loadu_si128(p + 1), t)),
                       _mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p + 2), t),
                                    _mm_subs_epu8(_mm_loadu_si128(p + 3), t)));
  } else {
    const __m128i t = _mm_set1_epi16(static_cast<short>(static_cast<std::uint16_t>(level.level)));
    any = _mm_or_si128(_mm_or_si128(_mm_subs_epu16(_mm_loadu_si128(p), t),
                                    _mm_subs_epu16(_mm_loadu_si128(p + 1), t)),
                       _mm_or_si128(_mm_subs_epu16(_mm_loadu_si128(p + 2), t),
                                    _mm_subs_epu16(_mm_loadu_si128(p + 3), t)));
  }
  return _mm_movemask_epi8(_mm_cmpeq_epi8(any, _mm_setzero_si128())) != 0xFFFF;
#else
  constexpr int n = 64 / static_cast<int>(sizeof(Pixel));
  bool any = false;
  for (int i = 0; i < n; ++i) any |= static_cast<int>(pixels[i]) > level.level;
  return any;
#endif
}

inline bool any_above(const std::uint8_t* pixels, const std::uint8_t* levels) noexcept {
#if defined(__SSE2__)
  const auto* p = reinterpret_cast<const __m128i*>(pixels);
  const auto* t = reinterpret_cast<const __m128i*>(levels);
  const __m128i any =
      _mm_or_si128(_mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p), _mm_loadu_si128(t)),
                                _mm_subs_epu8(_mm_loadu_si128(p + 1), _mm_loadu_si128(t + 1))),
                   _mm_or_si128(_mm_subs_epu8(_mm_loadu_si128(p + 2), _mm_loadu_si128(t + 2)),
                                _mm_subs_epu8(_mm_loadu_si128(p + 3), _mm_loadu_si128(t + 3))));
  return _mm_movemask_epi8(_mm_cmpeq_epi8(any, _mm_setzero_si128())) != 0xFFFF;
#else
  bool any = false;
  for (int i = 0; i < 64; ++i) any |= pixels[i] > levels[i];
  return any;
#endif
}

inline int level_at(const FixedLevel& level, int) noexcept { return level.level; }
inline int level_at(const PixelLevels& levels, int x) noexcept { return levels.levels[x]; }

// An open run's running sums while the scan walks a row.
struct OpenRun {
  int start = -1;
  std::int64_t weight = 0, wx = 0, wxx = 0;
  int peak = 0;
};

inline void close_run(OpenRun& open, int end, int y, std::vector<Run>& runs) {
  runs.push_back({.y = y,
                  .x0 = open.start,
                  .x1 = end,
                  .parent = static_cast<int>(runs.size()),
                  .weight = open.weight,
                  .wx = open.wx,
                  .wxx = open.wxx,
                  .peak = open.peak});
  open = OpenRun{};
}

template <class Pixel, class Levels>
inline void scan_pixels(const Pixel* row, const Levels& levels, int x_begin, int x_end, int y,
                        OpenRun& open, std::vector<Run>& runs) {
  for (int x = x_begin; x < x_end; ++x) {
    const int value = row[x];
    const int level = level_at(levels, x);
    if (value > level) {
      if (open.start < 0) open.start = x;
      const std::int64_t w = value - level;
      open.weight += w;
      open.wx += w * x;
      open.wxx += w * x * x;
      open.peak = std::max(open.peak, value);
    } else if (open.start >= 0) {
      close_run(open, x - 1, y, runs);
    }
  }
}

#if defined(__SSE2__)
// Bit i set where byte i of the 64 at `pixels` exceeds its level.
inline std::uint64_t foreground_mask(const std::uint8_t* pixels, const std::uint8_t* levels,
                                     int fixed) noexcept {
  const auto* p = reinterpret_cast<const __m128i*>(pixels);
  const __m128i zero = _mm_setzero_si128();
  std::uint64_t mask = 0;
  for (int k = 0; k < 4; ++k) {
    const __m128i t = levels != nullptr
                          ? _mm_loadu_si128(reinterpret_cast<const __m128i*>(levels) + k)
                          : _mm_set1_epi8(static_cast<char>(static_cast<std::uint8_t>(fixed)));
    const __m128i at_or_below = _mm_cmpeq_epi8(_mm_subs_epu8(_mm_loadu_si128(p + k), t), zero);
    const auto bits = static_cast<std::uint64_t>(~_mm_movemask_epi8(at_or_below) & 0xFFFF);
    mask |= bits << (16 * k);
  }
  return mask;
}

// The runs of a 64-pixel chunk from its foreground mask: only foreground pixels are visited.
template <class Levels>
inline void scan_mask(const std::uint8_t* row, const Levels& levels, int base, std::uint64_t mask,
                      int y, OpenRun& open, std::vector<Run>& runs) {
  if (open.start >= 0 && (mask & 1u) == 0) close_run(open, base - 1, y, runs);
  while (mask != 0) {
    const int start = __builtin_ctzll(mask);
    const std::uint64_t rest = ~(mask >> start);  // zeros where the run continues
    const int length = rest == 0 ? 64 - start : __builtin_ctzll(rest);
    if (open.start < 0) open.start = base + start;
    for (int x = base + start; x < base + start + length; ++x) {
      const int value = row[x];
      const std::int64_t w = value - level_at(levels, x);
      open.weight += w;
      open.wx += w * x;
      open.wxx += w * x * x;
      open.peak = std::max(open.peak, value);
    }
    const int end = start + length;
    if (end >= 64) return;  // the run may go on in the next chunk
    close_run(open, base + end - 1, y, runs);
    mask &= ~((std::uint64_t{1} << end) - 1);
  }
}
#endif

// Appends row y's runs. Chunks of 64 bytes with no foreground pixel are skipped with one test.
template <class Pixel, class Levels>
void scan_row(const Pixel* row, const Levels& levels, int width, int y, std::vector<Run>& runs) {
  constexpr int kChunk = 64 / static_cast<int>(sizeof(Pixel));
  OpenRun open;
  int x = 0;
  for (; x + kChunk <= width; x += kChunk) {
    bool any;
    if constexpr (std::is_same_v<Levels, FixedLevel>)
      any = any_above(row + x, levels);
    else
      any = any_above(row + x, FixedLevel{levels.floors[x / kChunk]}) &&
            any_above(row + x, levels.levels + x);
    if (!any) {
      if (open.start >= 0) close_run(open, x - 1, y, runs);
      continue;
    }
#if defined(__SSE2__)
    if constexpr (sizeof(Pixel) == 1) {
      std::uint64_t mask;
      if constexpr (std::is_same_v<Levels, FixedLevel>)
        mask = foreground_mask(row + x, nullptr, levels.level);
      else
        mask = foreground_mask(row + x, levels.levels + x, 0);
      scan_mask(row, levels, x, mask, y, open, runs);
      continue;
    }
#endif
    scan_pixels(row, levels, x, x + kChunk, y, open, runs);
  }
  scan_pixels(row, levels, x, width, y, open, runs);
  if (open.start >= 0) close_run(open, width - 1, y, runs);
}

inline int find_root(std::vector<Run>& runs, int i) noexcept {
  while (runs[i].parent != i) {
    runs[i].parent = runs[runs[i].parent].parent;  // path halving
    i = runs[i].parent;
  }
  return i;
}

inline void unite(std::vector<Run>& runs, int a, int b) noexcept {
  a = find_root(runs, a);
  b = find_root(runs, b);
  if (a == b) return;
  // The earlier run stays the root, so components come out in scan order of their first pixel.
  if (a < b)
    runs[b].parent = a;
  else
    runs[a].parent = b;
}

// 8-connectivity between the previous row's runs [p, p_end) and this row's [c, c_end).
void connect_rows(std::vector<Run>& runs, int p, int p_end, int c, int c_end) noexcept {
  for (int j = c; j < c_end; ++j) {
    while (p < p_end && runs[p].x1 + 1 < runs[j].x0) ++p;
    for (int k = p; k < p_end && runs[k].x0 <= runs[j].x1 + 1; ++k) unite(runs, k, j);
  }
}

// Gathers runs into components and applies the filters.
DetectionStats finish(int width, int height, const DetectOptions& options, DetectBuffers& scratch,
                      std::vector<Detection>& detections) {
  DetectionStats stats;
  auto& runs = scratch.runs;
  auto& component = scratch.component;
  auto& blobs = scratch.blobs;
  component.assign(runs.size(), -1);
  blobs.clear();
  for (int r = 0; r < static_cast<int>(runs.size()); ++r) {
    const int root = find_root(runs, r);
    int& index = component[root];
    if (index < 0) {
      if (static_cast<int>(blobs.size()) >= options.max_detections) {
        stats.truncated = true;
        continue;
      }
      index = static_cast<int>(blobs.size());
      blobs.push_back(
          {.x_min = runs[r].x0, .x_max = runs[r].x1, .y_min = runs[r].y, .y_max = runs[r].y});
    }
    const Run& run = runs[r];
    Moments& m = blobs[index];
    const std::int64_t y = run.y;
    m.weight += run.weight;
    m.wx += run.wx;
    m.wy += run.weight * y;
    m.wxx += run.wxx;
    m.wyy += run.weight * y * y;
    m.wxy += run.wx * y;
    m.area += run.x1 - run.x0 + 1;
    m.peak = std::max(m.peak, run.peak);
    m.x_min = std::min(m.x_min, run.x0);
    m.x_max = std::max(m.x_max, run.x1);
    m.y_max = std::max(m.y_max, run.y);
  }
  stats.components = static_cast<int>(blobs.size());
  detections.clear();
  for (std::size_t b = 0; b < blobs.size(); ++b) {
    const Moments& m = blobs[b];
    if (m.area < options.min_area_px || m.area > options.max_area_px) {
      ++stats.rejected_area;
      continue;
    }
    if (m.peak <= options.min_peak) {
      ++stats.rejected_peak;
      continue;
    }
    Detection d = to_detection(m, width, height, options);
    if (d.roundness < options.min_roundness) {
      ++stats.rejected_roundness;
      continue;
    }
    d.component = static_cast<int>(b);
    detections.push_back(d);
  }
  return stats;
}

// The two-centre fit of one merged component: weighted k-means (k = 2) on its pixels, started at
// the centroid ± one standard deviation along the major axis. Replaces `d` by one half and
// appends the other.
template <class Pixel, class LevelsForRow>
void split_component(const core::ImageView<Pixel>& image, const LevelsForRow& levels_for_row,
                     const DetectOptions& options, DetectBuffers& scratch, std::size_t index,
                     std::vector<Detection>& detections) {
  std::vector<Sample>& samples = scratch.samples;
  samples.clear();
  const int component = detections[index].component;
  for (int r = 0; r < static_cast<int>(scratch.runs.size()); ++r) {
    if (scratch.component[find_root(scratch.runs, r)] != component) continue;
    const auto& run = scratch.runs[r];
    const Pixel* row = image.row(run.y);
    const auto levels = levels_for_row(run.y);
    for (int x = run.x0; x <= run.x1; ++x)
      samples.push_back({static_cast<double>(x), static_cast<double>(run.y),
                         static_cast<double>(int{row[x]} - level_at(levels, x)), int{row[x]}});
  }
  if (samples.size() < 2) return;
  // Major axis of the weighted covariance.
  double sw = 0, sx = 0, sy = 0;
  for (const auto& p : samples) {
    sw += p.w;
    sx += p.w * p.x;
    sy += p.w * p.y;
  }
  const double mx = sx / sw, my = sy / sw;
  double cxx = 0, cyy = 0, cxy = 0;
  for (const auto& p : samples) {
    cxx += p.w * (p.x - mx) * (p.x - mx);
    cyy += p.w * (p.y - my) * (p.y - my);
    cxy += p.w * (p.x - mx) * (p.y - my);
  }
  cxx /= sw;
  cyy /= sw;
  cxy /= sw;
  const double angle = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
  const double spread = std::sqrt(
      std::max(0.0, 0.5 * (cxx + cyy) + std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy)));
  math::Vec2 centre[2] = {math::Vec2(mx + spread * std::cos(angle), my + spread * std::sin(angle)),
                          math::Vec2(mx - spread * std::cos(angle), my - spread * std::sin(angle))};
  std::vector<int>& side = scratch.side;
  side.assign(samples.size(), 0);
  for (int iteration = 0; iteration < 12; ++iteration) {
    double w[2] = {0, 0}, x[2] = {0, 0}, y[2] = {0, 0};
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const math::Vec2 p(samples[i].x, samples[i].y);
      side[i] = (p - centre[0]).squaredNorm() <= (p - centre[1]).squaredNorm() ? 0 : 1;
      w[side[i]] += samples[i].w;
      x[side[i]] += samples[i].w * samples[i].x;
      y[side[i]] += samples[i].w * samples[i].y;
    }
    if (w[0] <= 0.0 || w[1] <= 0.0) return;  // not two markers after all
    const math::Vec2 next[2] = {math::Vec2(x[0] / w[0], y[0] / w[0]),
                                math::Vec2(x[1] / w[1], y[1] / w[1])};
    const bool still = (next[0] - centre[0]).norm() < 1e-6 && (next[1] - centre[1]).norm() < 1e-6;
    centre[0] = next[0];
    centre[1] = next[1];
    if (still) break;
  }
  Detection halves[2];
  for (int h = 0; h < 2; ++h) {
    Moments m{.x_min = image.width, .x_max = -1, .y_min = image.height, .y_max = -1};
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (side[i] == h)
        add_pixel(m, static_cast<int>(samples[i].x), static_cast<int>(samples[i].y),
                  static_cast<std::int64_t>(samples[i].w), samples[i].value);
    if (m.weight <= 0) return;
    halves[h] = to_detection(m, image.width, image.height, options);
    halves[h].merged = false;
    halves[h].split = true;
    halves[h].component = component;
  }
  detections[index] = halves[0];
  detections.push_back(halves[1]);
}

template <class Pixel, class LevelsForRow>
DetectionStats detect(const core::ImageView<Pixel>& image, const LevelsForRow& levels_for_row,
                      const DetectOptions& options, DetectBuffers& scratch,
                      std::vector<Detection>& detections) {
  auto& runs = scratch.runs;
  runs.clear();
  int previous_begin = 0;
  int previous_end = 0;
  for (int y = 0; y < image.height; ++y) {
    const int begin = static_cast<int>(runs.size());
    scan_row(image.row(y), levels_for_row(y), image.width, y, runs);
    const int end = static_cast<int>(runs.size());
    if (previous_end > previous_begin && end > begin)
      connect_rows(runs, previous_begin, previous_end, begin, end);
    previous_begin = begin;
    previous_end = end;
  }
  DetectionStats stats = finish(image.width, image.height, options, scratch, detections);
  if (options.split_merged) {
    const std::size_t n = detections.size();
    for (std::size_t i = 0; i < n; ++i)
      if (detections[i].merged)
        split_component(image, levels_for_row, options, scratch, i, detections);
  }
  return stats;
}

// The buffers of a scratch, after the checks every entry point makes.
DetectBuffers& checked_buffers(const DetectOptions& options, DetectScratch& scratch) {
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  return detail::buffers_of(scratch);
}

}  // namespace

core::Result<void> DetectOptions::validate() const {
  const auto bad = [](std::string_view field, const std::string& what) {
    return core::invalid_argument(fmt::format("detect options: {} {}", field, what));
  };
  // A threshold of 0 would take every pixel of the background (or, absolute, of the frame).
  if (threshold < 1 || threshold > 65535)
    return bad("threshold", fmt::format("{} must be in [1, 65535] grey levels", threshold));
  if (!(adaptive_sigmas >= 0.0) || !std::isfinite(adaptive_sigmas))
    return bad("adaptive_sigmas", fmt::format("{} must be finite and ≥ 0", adaptive_sigmas));
  if (min_area_px < 1) return bad("min_area_px", fmt::format("{} must be ≥ 1 pixel", min_area_px));
  if (max_area_px < min_area_px)
    return bad("max_area_px",
               fmt::format("{} must be ≥ min_area_px ({})", max_area_px, min_area_px));
  if (!(min_roundness >= 0.0 && min_roundness <= 1.0))
    return bad("min_roundness", fmt::format("{} must be in [0, 1]", min_roundness));
  if (!(merged_roundness >= 0.0 && merged_roundness <= 1.0))
    return bad("merged_roundness", fmt::format("{} must be in [0, 1]", merged_roundness));
  if (min_peak < 0 || min_peak > 65535)
    return bad("min_peak", fmt::format("{} must be in [0, 65535] grey levels", min_peak));
  if (max_detections < 1)
    return bad("max_detections", fmt::format("{} must be ≥ 1", max_detections));
  return core::ok();
}

DetectScratch::DetectScratch(std::unique_ptr<detail::DetectBuffers> buffers) noexcept
    : buffers_(std::move(buffers)) {}
DetectScratch::DetectScratch(DetectScratch&&) noexcept = default;
DetectScratch& DetectScratch::operator=(DetectScratch&&) noexcept = default;
DetectScratch::~DetectScratch() = default;

DetectScratch make_detect_scratch(int width, int height, const DetectOptions& options) {
  KINEMA_ASSERT(width >= 0 && height >= 0, "make_detect_scratch: negative image size");
  auto buffers = std::make_unique<detail::DetectBuffers>();
  // A frame of markers has a run per marker row: a few per image row leaves room for a busy
  // frame; the components are capped by max_detections.
  const auto runs = static_cast<std::size_t>(4 * height + 64);
  buffers->runs.reserve(runs);
  buffers->component.reserve(runs);
  buffers->blobs.reserve(
      std::min(runs, static_cast<std::size_t>(std::max(0, options.max_detections))));
  const auto samples = static_cast<std::size_t>(std::clamp(width, 0, 1024));
  buffers->samples.reserve(samples);
  buffers->side.reserve(samples);
  return DetectScratch(std::move(buffers));
}

Subtraction prepare_subtraction(const Background& background, const DetectOptions& options) {
  const core::Result<void> valid = options.validate();
  KINEMA_ASSERT(valid.has_value(), valid.error().message);
  Subtraction s;
  s.width = background.width;
  s.height = background.height;
  s.threshold.resize(background.level.size());
  for (std::size_t i = 0; i < background.level.size(); ++i) {
    double level = background.level[i] + options.threshold;
    if (options.adaptive_sigmas > 0.0 && i < background.spread.size())
      level = std::max(level, background.level[i] + options.adaptive_sigmas * background.spread[i]);
    s.threshold[i] = static_cast<std::uint8_t>(std::clamp(std::lround(level), 0L, 255L));
  }
  const int chunks = s.width / 64;
  s.chunk_floor.assign(static_cast<std::size_t>(chunks) * s.height, 0);
  for (int y = 0; y < s.height; ++y)
    for (int k = 0; k < chunks; ++k) {
      const auto first = s.threshold.begin() + static_cast<std::ptrdiff_t>(y) * s.width + 64 * k;
      s.chunk_floor[static_cast<std::size_t>(y) * chunks + k] =
          *std::min_element(first, first + 64);
    }
  return s;
}

DetectionStats detect_markers(const core::ImageView8& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections,
                              const Subtraction* subtraction) {
  KINEMA_ASSERT(image.valid(), "detect_markers: invalid image view");
  DetectBuffers& buffers = checked_buffers(options, scratch);
  if (subtraction == nullptr) {
    const FixedLevel level{std::min(options.threshold, 255)};  // 8 bits saturate
    return detect(
        image, [&](int) { return level; }, options, buffers, detections);
  }
  KINEMA_ASSERT(
      subtraction->width == image.width && subtraction->height == image.height &&
          subtraction->threshold.size() == static_cast<std::size_t>(image.width) * image.height,
      "detect_markers: the background does not match the image size");
  KINEMA_ASSERT(
      subtraction->chunk_floor.size() == static_cast<std::size_t>(image.width / 64) * image.height,
      "detect_markers: the background was not made by prepare_subtraction");
  const std::uint8_t* levels = subtraction->threshold.data();
  const std::uint8_t* floors = subtraction->chunk_floor.data();
  const auto width = static_cast<std::size_t>(image.width);
  const auto chunks = static_cast<std::size_t>(image.width / 64);
  return detect(
      image,
      [&](int y) {
        return PixelLevels{levels + width * static_cast<std::size_t>(y),
                           floors + chunks * static_cast<std::size_t>(y)};
      },
      options, buffers, detections);
}

DetectionStats detect_markers(const core::ImageView16& image, const DetectOptions& options,
                              DetectScratch& scratch, std::vector<Detection>& detections) {
  KINEMA_ASSERT(image.valid(), "detect_markers: invalid image view");
  DetectBuffers& buffers = checked_buffers(options, scratch);
  const FixedLevel level{options.threshold};
  return detect(
      image, [&](int) { return level; }, options, buffers, detections);
}

std::vector<std::vector<Detection>> detect_markers_batch(
    std::span<const core::ImageView8> images, const DetectOptions& options,
    std::span<const Subtraction* const> subtractions, int threads) {
  KINEMA_ASSERT(subtractions.empty() || subtractions.size() == images.size(),
                "detect_markers_batch: one background per image, or none");
  std::vector<std::vector<Detection>> out(images.size());
  if (images.empty()) return out;
  // One worker per thread, each with its own scratch, taking frames one at a time.
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(core::thread_count(threads)), images.size());
  std::atomic<std::size_t> next{0};
  core::parallel_for(workers, static_cast<int>(workers), [&](std::size_t) {
    DetectScratch scratch = make_detect_scratch(images[0].width, images[0].height, options);
    for (std::size_t i = next++; i < images.size(); i = next++)
      (void)detect_markers(images[i], options, scratch, out[i],
                           subtractions.empty() ? nullptr : subtractions[i]);
  });
  return out;
}

void append_observations(std::span<const Detection> detections, int camera,
                         ObservationFrame& frame) {
  frame.reserve(frame.size() + detections.size());
  for (const Detection& d : detections)
    frame.push_back({.camera = camera, .pixel = d.centroid_px, .weight = d.roundness});
}

}  // namespace kinema::mocap
