#pragma once
// Private to io: the C3D data section's layout (checked once against the file's size) and the
// one decoding kernel that the owning reader (parse_c3d), the mapped reader (decode_c3d_frames)
// and their tests share, so that every path gives the same values bit for bit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string_view>
#include <vector>

#include "c3d_bytes.hpp"
#include "c3d_detail.hpp"

#include "kinema/core/result.hpp"
#include "kinema/io/c3d.hpp"

namespace kinema::io::detail {

/// Where the data are and how to scale them; every offset lies within the file it was made for.
struct C3dDataLayout {
  C3dProcessor processor = C3dProcessor::kIntel;
  C3dStorage storage = C3dStorage::kFloat;
  std::size_t start = 0;        // byte of the first frame
  std::size_t frame_bytes = 0;  // 0 for frames without points or analog values
  std::size_t frames = 0;
  std::size_t points = 0;
  std::size_t channels = 0;
  std::size_t samples_per_frame = 0;
  double scale = 1.0;            // integer storage: the header's scale; float: 1
  double residual_scale = 1.0;   // |the header's scale|
  std::vector<double> factor{};  // per channel: SCALE · GEN_SCALE
  std::vector<double> offset{};  // per channel: |OFFSET|
  bool unsigned_samples = false;
  // The ROTATION section: rotations × 17 floats per sample, ratio samples per frame.
  std::size_t rotation_start = 0;
  std::size_t rotations = 0;
  std::size_t rotation_ratio = 0;
};

/// The frame count (written to file.frame_count and file.first_frame), the data section's
/// layout, and the ROTATION group's labels and rates (file.rotations), each section's size
/// checked against `bytes`.
[[nodiscard]] core::Result<C3dDataLayout> c3d_data_layout(C3dFile& file, const C3dHeader& header,
                                                          std::span<const std::uint8_t> bytes,
                                                          std::string_view name,
                                                          const C3dReadOptions& options);

/// Everything parse_c3d reads but the data (the header, the parameters, what they say, the frame
/// count), into `file`; and the data's layout, checked against `bytes`.
[[nodiscard]] core::Result<C3dDataLayout> parse_c3d_metadata(std::span<const std::uint8_t> bytes,
                                                             std::string_view name,
                                                             const C3dReadOptions& options,
                                                             C3dFile& file);

/// Appends the data of `l` (points, residuals, masks, analog values, rotations) to `file`'s
/// arrays, which it reserves first.
void read_c3d_data(C3dFile& file, const C3dDataLayout& l, std::span<const std::uint8_t> bytes);

/// Decodes `frames` frames from `q` (a frame boundary of the data section), calling
/// `point(position, residual, mask)` for every point sample in file order when kPoints and
/// `analog(value)` for every analog value when kAnalog; the positions are multiplied by
/// `point_scale` after the storage's own scale (so 1 gives parse_c3d's values exactly).
template <C3dProcessor P, C3dStorage S, bool kPoints, bool kAnalog, class PointOut, class AnalogOut>
void decode_c3d_kernel(const C3dDataLayout& l, const std::uint8_t* q, std::size_t frames,
                       double point_scale, PointOut&& point, AnalogOut&& analog) {
  constexpr bool kFloat = S == C3dStorage::kFloat;
  constexpr std::size_t kValue = kFloat ? 4 : 2;
  const double scale = l.scale;
  const double residual_scale = l.residual_scale;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double* factor = l.factor.data();
  const double* offset = l.offset.data();
  const std::size_t point_bytes = 4 * kValue * l.points;
  const std::size_t analog_values = l.channels * l.samples_per_frame;
  for (std::size_t frame = 0; frame < frames; ++frame) {
    if constexpr (kPoints) {
      for (std::size_t p = 0; p < l.points; ++p, q += 4 * kValue) {
        double x = 0.0;
        double y = 0.0;
        double z = 0.0;
        int word = -1;
        if constexpr (kFloat) {
          x = load_f32<P>(q);
          y = load_f32<P>(q + 4);
          z = load_f32<P>(q + 8);
          const float w = load_f32<P>(q + 12);
          // The fourth float holds the integer word: camera mask (high byte), residual (low).
          if (!std::signbit(w) && !std::isnan(w))
            word = w >= 32767.0f ? 32767 : static_cast<int>(w);
        } else {
          x = load_i16<P>(q) * scale;
          y = load_i16<P>(q + 2) * scale;
          z = load_i16<P>(q + 4) * scale;
          word = load_i16<P>(q + 6);
        }
        const bool valid = word >= 0 && !std::isnan(x) && !std::isnan(y) && !std::isnan(z);
        if (valid)
          point(math::Vec3(x * point_scale, y * point_scale, z * point_scale),
                static_cast<float>((word & 0xff) * residual_scale),
                static_cast<std::uint8_t>((word >> 8) & 0x7f));
        else
          point(math::Vec3(nan, nan, nan), -1.0f, std::uint8_t{0});
      }
    } else {
      q += point_bytes;
    }
    if constexpr (kAnalog) {
      for (std::size_t sample = 0; sample < l.samples_per_frame; ++sample) {
        for (std::size_t c = 0; c < l.channels; ++c, q += kValue) {
          double raw = 0.0;
          if constexpr (kFloat)
            raw = load_f32<P>(q);
          else
            raw = l.unsigned_samples ? static_cast<double>(load_u16<P>(q))
                                     : static_cast<double>(load_i16<P>(q));
          analog((raw - offset[c]) * factor[c]);
        }
      }
    } else {
      q += analog_values * kValue;
    }
  }
}

/// Decodes rotation samples [first, first + count) (counted from the first frame), calling
/// `out(transform, reliability)` for each body of each sample; translations times `point_scale`.
template <C3dProcessor P, class RotationOut>
void decode_c3d_rotations(const C3dDataLayout& l, std::span<const std::uint8_t> bytes,
                          std::size_t first, std::size_t count, double point_scale,
                          RotationOut&& out) {
  const std::uint8_t* q = bytes.data() + l.rotation_start + first * l.rotations * 17 * 4;
  for (std::size_t s = 0; s < count * l.rotations; ++s, q += 17 * 4) {
    math::Mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        m(r, c) = static_cast<double>(load_f32<P>(q + 4 * static_cast<std::size_t>(4 * c + r)));
    if (point_scale != 1.0) m.block<3, 1>(0, 3) *= point_scale;
    out(m, load_f32<P>(q + 64));
  }
}

/// Calls `body.template operator()<P, S>()` for the processor and storage of `l` (one
/// instantiation of the kernels per combination).
template <class Body>
void dispatch_c3d(const C3dDataLayout& l, Body&& body) {
  const auto storage = [&]<C3dProcessor P>() {
    if (l.storage == C3dStorage::kFloat)
      body.template operator()<P, C3dStorage::kFloat>();
    else
      body.template operator()<P, C3dStorage::kInteger>();
  };
  switch (l.processor) {
    case C3dProcessor::kIntel:
      storage.template operator()<C3dProcessor::kIntel>();
      break;
    case C3dProcessor::kDec:
      storage.template operator()<C3dProcessor::kDec>();
      break;
    case C3dProcessor::kMips:
      storage.template operator()<C3dProcessor::kMips>();
      break;
  }
}

}  // namespace kinema::io::detail
