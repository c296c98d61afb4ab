#pragma once
/// @file
/// Grey images: a non-owning view (pointer, size, stride) that any frame source can hand to the
/// image-processing functions, and a small owning image. Pixel (0, 0) is the top-left pixel; x
/// grows to the right, y downwards; row y starts `stride_bytes * y` bytes after `data`.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "kinema/core/assert.hpp"

namespace kinema::core {

/// A borrowed grey image of `Pixel` (std::uint8_t or std::uint16_t). Holds no memory; valid as
/// long as the caller's buffer is. `stride_bytes` may exceed `width * sizeof(Pixel)` (padded rows,
/// a region of a larger frame) but not be smaller.
template <class Pixel>
struct ImageView {
  const Pixel* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride_bytes = 0;

  /// The pixels of row y (0 ≤ y < height).
  [[nodiscard]] const Pixel* row(int y) const noexcept {
    return reinterpret_cast<const Pixel*>(reinterpret_cast<const std::byte*>(data) +
                                          stride_bytes * static_cast<std::ptrdiff_t>(y));
  }
  /// The pixel at (x, y); a broken contract outside the image.
  [[nodiscard]] Pixel at(int x, int y) const {
    KINEMA_ASSERT(x >= 0 && y >= 0 && x < width && y < height, "pixel outside the image");
    return row(y)[x];
  }
  /// True when the view describes memory: non-negative size, data for a non-empty image, and a
  /// stride of at least one row.
  [[nodiscard]] bool valid() const noexcept {
    if (width < 0 || height < 0) return false;
    if (width == 0 || height == 0) return true;
    return data != nullptr && stride_bytes >= static_cast<std::ptrdiff_t>(width) *
                                                  static_cast<std::ptrdiff_t>(sizeof(Pixel));
  }
};

using ImageView8 = ImageView<std::uint8_t>;
using ImageView16 = ImageView<std::uint16_t>;

/// An owned grey image with tightly packed rows (stride = width pixels).
template <class Pixel>
struct Image {
  int width = 0;
  int height = 0;
  std::vector<Pixel> pixels{};  ///< Row-major, width × height.

  Image() = default;
  /// A width × height image filled with `value`. Precondition: width, height ≥ 0.
  Image(int w, int h, Pixel value = Pixel{0}) : width(w), height(h) {
    KINEMA_ASSERT(w >= 0 && h >= 0, "negative image size");
    pixels.assign(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), value);
  }
  [[nodiscard]] Pixel* row(int y) noexcept {
    return pixels.data() + static_cast<std::size_t>(y) * width;
  }
  [[nodiscard]] const Pixel* row(int y) const noexcept {
    return pixels.data() + static_cast<std::size_t>(y) * width;
  }
  [[nodiscard]] Pixel& at(int x, int y) {
    KINEMA_ASSERT(x >= 0 && y >= 0 && x < width && y < height, "pixel outside the image");
    return row(y)[x];
  }
  [[nodiscard]] Pixel at(int x, int y) const {
    KINEMA_ASSERT(x >= 0 && y >= 0 && x < width && y < height, "pixel outside the image");
    return row(y)[x];
  }
  /// A view of the whole image, valid while this image lives and is not resized.
  [[nodiscard]] ImageView<Pixel> view() const noexcept {
    return {pixels.data(), width, height,
            static_cast<std::ptrdiff_t>(width) * static_cast<std::ptrdiff_t>(sizeof(Pixel))};
  }
};

using Image8 = Image<std::uint8_t>;
using Image16 = Image<std::uint16_t>;

}  // namespace kinema::core
