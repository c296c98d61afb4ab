#include "kinema/io/image.hpp"

#include <fmt/format.h>
#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "kinema/core/file.hpp"

namespace kinema::io {
namespace {

using core::ErrorCode;
using core::make_error;

// libpng reports errors by longjmp. The functions that call setjmp below keep only trivially
// destructible locals alive across it; every C++ object (the output buffer, the error text) lives
// in the caller and is reached through this state, so a longjmp skips no destructor.
struct PngState {
  const unsigned char* data = nullptr;
  std::size_t size = 0;
  std::size_t position = 0;
  char message[200] = {};
  // Decoding: the caller's allocator, called once the size is known.
  void* owner = nullptr;
  unsigned char* (*allocate)(void* owner, int width, int height, int bytes_per_pixel) = nullptr;
  // Encoding: the caller's output string.
  std::string* output = nullptr;
  bool too_large = false;
};

void on_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

void on_read(png_structp png, png_bytep out, png_size_t count) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (state->size - state->position < count) png_error(png, "the file ends early");
  std::memcpy(out, state->data + state->position, count);
  state->position += count;
}

void on_write(png_structp png, png_bytep data, png_size_t count) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  state->output->append(reinterpret_cast<const char*>(data), count);
}
void on_flush(png_structp) {}

// Decodes into grey pixels of `bytes_per_pixel` (1, or 2 in host order). Returns false with
// state->message set on failure.
bool decode(PngState* state, int bytes_per_pixel) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, state, on_error, on_warning);
  if (png == nullptr) {
    std::snprintf(state->message, sizeof state->message, "libpng could not start");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    std::snprintf(state->message, sizeof state->message, "libpng could not start");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, state, on_read);
  png_set_user_limits(png, kMaxImageSide, kMaxImageSide);
  png_set_chunk_malloc_max(png, std::size_t{1} << 24);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info);
  const int colour = png_get_color_type(png, info);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if ((colour & PNG_COLOR_MASK_ALPHA) != 0) png_set_strip_alpha(png);
  if ((colour & PNG_COLOR_MASK_COLOR) != 0) png_set_rgb_to_gray_fixed(png, 1, -1, -1);
  const bool sixteen = depth == 16;
  if (sixteen && bytes_per_pixel == 1) png_set_strip_16(png);
  if (sixteen && bytes_per_pixel == 2) {
    const unsigned probe = 1;
    unsigned char first = 0;
    std::memcpy(&first, &probe, 1);
    if (first == 1) png_set_swap(png);  // PNG stores big-endian samples
  }
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  // 8-bit sources asked for 16 bits are read as 8 and widened by the caller.
  const int stored_bytes = sixteen ? bytes_per_pixel : 1;
  if (png_get_rowbytes(png, info) != static_cast<std::size_t>(width) * stored_bytes)
    png_error(png, "unexpected row layout after conversion to grey");
  unsigned char* pixels = state->allocate(state->owner, static_cast<int>(width),
                                          static_cast<int>(height), stored_bytes);
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 y = 0; y < height; ++y)
      png_read_row(png, pixels + static_cast<std::size_t>(y) * width * stored_bytes, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool encode(PngState* state, const unsigned char* data, int width, int height,
            std::ptrdiff_t stride, int depth, int level) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, on_error, on_warning);
  if (png == nullptr) {
    std::snprintf(state->message, sizeof state->message, "libpng could not start");
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    std::snprintf(state->message, sizeof state->message, "libpng could not start");
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, state, on_write, on_flush);
  png_set_compression_level(png, level);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), depth,
               PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (depth == 16) {
    const unsigned probe = 1;
    unsigned char first = 0;
    std::memcpy(&first, &probe, 1);
    if (first == 1) png_set_swap(png);
  }
  for (int y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(data + stride * static_cast<std::ptrdiff_t>(y)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct Buffer {
  std::vector<unsigned char> bytes;
  int width = 0;
  int height = 0;
  int bytes_per_pixel = 1;
};

unsigned char* allocate_buffer(void* owner, int width, int height, int bytes_per_pixel) {
  auto* buffer = static_cast<Buffer*>(owner);
  buffer->width = width;
  buffer->height = height;
  buffer->bytes_per_pixel = bytes_per_pixel;
  buffer->bytes.assign(static_cast<std::size_t>(width) * height * bytes_per_pixel, 0);
  return buffer->bytes.data();
}

core::Result<Buffer> decode_to_buffer(std::string_view bytes, const std::string& label,
                                      int bytes_per_pixel) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kSignature, 8) != 0)
    return make_error(ErrorCode::kParse, "not a PNG file (no PNG signature)",
                      {.file = label, .byte_offset = 0});
  // The IHDR chunk always comes first: refuse an oversized image by its header, before libpng
  // (which reports its own limits only as "Invalid IHDR data").
  if (bytes.size() >= 24 && std::memcmp(bytes.data() + 12, "IHDR", 4) == 0) {
    const auto be32 = [&](std::size_t at) {
      std::uint32_t v = 0;
      for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
      return v;
    };
    const std::uint32_t width = be32(16);
    const std::uint32_t height = be32(20);
    if (width > static_cast<std::uint32_t>(kMaxImageSide) ||
        height > static_cast<std::uint32_t>(kMaxImageSide))
      return make_error(
          ErrorCode::kOutOfRange,
          fmt::format("the image is {}×{} pixels, larger than kinema reads ({} a side at most)",
                      width, height, kMaxImageSide),
          {.file = label, .byte_offset = 16});
  }
  Buffer buffer;
  PngState state;
  state.data = reinterpret_cast<const unsigned char*>(bytes.data());
  state.size = bytes.size();
  state.owner = &buffer;
  state.allocate = allocate_buffer;
  if (!decode(&state, bytes_per_pixel)) {
    const std::string message = state.message;
    return make_error(ErrorCode::kParse, fmt::format("malformed PNG: {}", message),
                      {.file = label, .byte_offset = static_cast<std::int64_t>(state.position)});
  }
  return buffer;
}

template <class Pixel>
core::Result<std::string> encode_view(const core::ImageView<Pixel>& image,
                                      const PngWriteOptions& options) {
  if (!image.valid() || image.width == 0 || image.height == 0)
    return make_error(ErrorCode::kInvalidArgument, "cannot write an empty or invalid image as PNG");
  if (image.width > kMaxImageSide || image.height > kMaxImageSide)
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("a {}×{} image exceeds the {} pixels a side kinema writes",
                                  image.width, image.height, kMaxImageSide));
  std::string out;
  PngState state;
  state.output = &out;
  const int level = std::clamp(options.compression_level, 1, 9);
  if (!encode(&state, reinterpret_cast<const unsigned char*>(image.data), image.width, image.height,
              image.stride_bytes, 8 * static_cast<int>(sizeof(Pixel)), level))
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("libpng could not encode the image: {}", state.message));
  return out;
}

template <class Pixel>
core::Result<void> write_view(const std::filesystem::path& path,
                              const core::ImageView<Pixel>& image, const PngWriteOptions& options) {
  auto bytes = encode_view(image, options);
  if (!bytes) {
    core::Error e = bytes.error();
    e.location.file = path.string();
    return e;
  }
  return core::write_file_atomic(path, *bytes);
}

template <class Pixel>
core::Result<core::Image<Pixel>> decode_raw(std::string_view bytes, const RawFormat& format,
                                            const std::string& label) {
  if (auto valid = format.validate(); !valid) {
    core::Error e = valid.error();
    e.location.file = label;
    return e;
  }
  if (format.bits_per_pixel != 8 * static_cast<int>(sizeof(Pixel)))
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("a {}-bit raw format read as {}-bit pixels",
                                  format.bits_per_pixel, 8 * sizeof(Pixel)),
                      {.file = label});
  const std::size_t row_bytes = static_cast<std::size_t>(format.width) * sizeof(Pixel);
  const std::size_t stride =
      format.stride_bytes == 0 ? row_bytes : static_cast<std::size_t>(format.stride_bytes);
  const std::size_t expected =
      format.header_bytes + stride * static_cast<std::size_t>(format.height - 1) + row_bytes;
  const std::size_t padded = format.header_bytes + stride * static_cast<std::size_t>(format.height);
  if (bytes.size() < expected)
    return make_error(
        ErrorCode::kParse,
        fmt::format("the raw frame ends after {} bytes; a {}×{} {}-bit frame needs {}",
                    bytes.size(), format.width, format.height, format.bits_per_pixel, expected),
        {.file = label, .byte_offset = static_cast<std::int64_t>(bytes.size())});
  if (bytes.size() != expected && bytes.size() != padded)
    return make_error(
        ErrorCode::kParse,
        fmt::format(
            "{} bytes left after the {}×{} {}-bit frame: the layout (size, depth, stride or "
            "header) does not match the file",
            bytes.size() - expected, format.width, format.height, format.bits_per_pixel),
        {.file = label, .byte_offset = static_cast<std::int64_t>(expected)});
  core::Image<Pixel> image(format.width, format.height);
  for (int y = 0; y < format.height; ++y) {
    const char* source = bytes.data() + format.header_bytes + stride * static_cast<std::size_t>(y);
    Pixel* row = image.row(y);
    if constexpr (sizeof(Pixel) == 1) {
      std::memcpy(row, source, row_bytes);
    } else {
      for (int x = 0; x < format.width; ++x) {
        const auto lo = static_cast<unsigned char>(source[2 * x + (format.big_endian ? 1 : 0)]);
        const auto hi = static_cast<unsigned char>(source[2 * x + (format.big_endian ? 0 : 1)]);
        row[x] = static_cast<Pixel>(lo | (hi << 8));
      }
    }
  }
  return image;
}

}  // namespace

core::Result<core::Image8> decode_png8(std::string_view bytes, const std::string& label) {
  auto buffer = decode_to_buffer(bytes, label, 1);
  if (!buffer) return buffer.error();
  core::Image8 image;
  image.width = buffer->width;
  image.height = buffer->height;
  image.pixels = std::move(buffer->bytes);
  return image;
}

core::Result<core::Image16> decode_png16(std::string_view bytes, const std::string& label) {
  auto buffer = decode_to_buffer(bytes, label, 2);
  if (!buffer) return buffer.error();
  core::Image16 image(buffer->width, buffer->height);
  if (buffer->bytes_per_pixel == 2) {
    std::memcpy(image.pixels.data(), buffer->bytes.data(), buffer->bytes.size());
  } else {
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      image.pixels[i] = static_cast<std::uint16_t>(buffer->bytes[i] * 257u);
  }
  return image;
}

core::Result<core::Image8> read_png8(const std::filesystem::path& path) {
  auto bytes = core::read_file(path);
  if (!bytes) return bytes.error();
  return decode_png8(*bytes, path.string());
}

core::Result<core::Image16> read_png16(const std::filesystem::path& path) {
  auto bytes = core::read_file(path);
  if (!bytes) return bytes.error();
  return decode_png16(*bytes, path.string());
}

core::Result<std::string> encode_png(const core::ImageView8& image,
                                     const PngWriteOptions& options) {
  return encode_view(image, options);
}
core::Result<std::string> encode_png(const core::ImageView16& image,
                                     const PngWriteOptions& options) {
  return encode_view(image, options);
}
core::Result<void> write_png(const std::filesystem::path& path, const core::ImageView8& image,
                             const PngWriteOptions& options) {
  return write_view(path, image, options);
}
core::Result<void> write_png(const std::filesystem::path& path, const core::ImageView16& image,
                             const PngWriteOptions& options) {
  return write_view(path, image, options);
}

core::Result<void> RawFormat::validate() const {
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("a raw frame of {}×{} pixels: each side must be 1 … {}", width,
                                  height, kMaxImageSide));
  if (bits_per_pixel != 8 && bits_per_pixel != 16)
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("raw frames are 8 or 16 bits a pixel, not {}", bits_per_pixel));
  const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(width) * (bits_per_pixel / 8);
  if (stride_bytes != 0 && stride_bytes < row)
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("a stride of {} bytes is shorter than a row of {} bytes", stride_bytes, row));
  return core::ok();
}

core::Result<core::Image8> decode_raw8(std::string_view bytes, const RawFormat& format,
                                       const std::string& label) {
  return decode_raw<std::uint8_t>(bytes, format, label);
}
core::Result<core::Image16> decode_raw16(std::string_view bytes, const RawFormat& format,
                                         const std::string& label) {
  return decode_raw<std::uint16_t>(bytes, format, label);
}

}  // namespace kinema::io
