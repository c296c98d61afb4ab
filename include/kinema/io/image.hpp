#pragma once
/// @file
/// Grey camera frames on disk: PNG (read and write, through libpng) and headerless raw 8/16-bit
/// frames. Pixel values are kept as stored: no gamma or colour-space conversion is applied, because
/// marker detection wants the sensor's numbers. Colour PNGs are reduced to luminance (libpng's
/// Rec. 709 weights), alpha is dropped, palettes and 1/2/4-bit grey are expanded.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/image.hpp"
#include "kinema/core/result.hpp"

namespace kinema::io {

/// Largest width or height a reader accepts (pixels); larger files are refused before any
/// allocation (kOutOfRange).
inline constexpr int kMaxImageSide = 16384;

/// Decodes a PNG held in memory into 8-bit grey. 16-bit files keep their high byte. `label` names
/// the input in errors. Fails with kParse (location: label and the byte offset reached) on a
/// malformed or truncated file, kOutOfRange when a side exceeds kMaxImageSide.
[[nodiscard]] core::Result<core::Image8> decode_png8(std::string_view bytes,
                                                     const std::string& label = "<memory>");

/// Decodes a PNG held in memory into 16-bit grey; 8-bit files are widened exactly (v × 257, so
/// 255 → 65535). Errors as decode_png8.
[[nodiscard]] core::Result<core::Image16> decode_png16(std::string_view bytes,
                                                       const std::string& label = "<memory>");

/// Reads a PNG file as 8-bit grey; kIo when it cannot be read, otherwise as decode_png8.
[[nodiscard]] core::Result<core::Image8> read_png8(const std::filesystem::path& path);
/// Reads a PNG file as 16-bit grey; kIo when it cannot be read, otherwise as decode_png16.
[[nodiscard]] core::Result<core::Image16> read_png16(const std::filesystem::path& path);

/// How fast `encode_png` compresses: zlib level 1 (fast, for takes of many frames) … 9 (small).
struct PngWriteOptions {
  int compression_level = 3;
};

/// Encodes a grey image as PNG (8- or 16-bit grey, not interlaced). Fails with kInvalidArgument for
/// an invalid or empty view or a side above kMaxImageSide.
[[nodiscard]] core::Result<std::string> encode_png(const core::ImageView8& image,
                                                   const PngWriteOptions& options = {});
[[nodiscard]] core::Result<std::string> encode_png(const core::ImageView16& image,
                                                   const PngWriteOptions& options = {});

/// Encodes and writes atomically (core::write_file_atomic): a failure leaves no file behind.
[[nodiscard]] core::Result<void> write_png(const std::filesystem::path& path,
                                           const core::ImageView8& image,
                                           const PngWriteOptions& options = {});
[[nodiscard]] core::Result<void> write_png(const std::filesystem::path& path,
                                           const core::ImageView16& image,
                                           const PngWriteOptions& options = {});

/// Layout of a headerless raw frame: `header_bytes` skipped, then `height` rows of `width` pixels
/// of `bits_per_pixel` (8 or 16) each, rows `stride_bytes` apart (0: tightly packed). 16-bit pixels
/// are little-endian unless `big_endian`.
struct RawFormat {
  int width = 0;
  int height = 0;
  int bits_per_pixel = 8;
  std::ptrdiff_t stride_bytes = 0;
  std::size_t header_bytes = 0;
  bool big_endian = false;

  /// Fails with kInvalidArgument, saying which, for a non-positive or oversized side, a bit depth
  /// other than 8 or 16, or a stride shorter than a row.
  [[nodiscard]] core::Result<void> validate() const;
};

/// Decodes a raw 8-bit frame (format.bits_per_pixel must be 8). Fails with kInvalidArgument for a
/// bad format and kParse (byte offset: where the data ends) when `bytes` is shorter than the frame;
/// trailing bytes are an error too (a wrong size usually means a wrong layout).
[[nodiscard]] core::Result<core::Image8> decode_raw8(std::string_view bytes,
                                                     const RawFormat& format,
                                                     const std::string& label = "<memory>");
/// Decodes a raw 16-bit frame (format.bits_per_pixel must be 16). Errors as decode_raw8.
[[nodiscard]] core::Result<core::Image16> decode_raw16(std::string_view bytes,
                                                       const RawFormat& format,
                                                       const std::string& label = "<memory>");

}  // namespace kinema::io
