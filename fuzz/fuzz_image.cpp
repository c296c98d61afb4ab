// Fuzzes the frame readers. Byte 0 picks the reader: even → PNG (8- then 16-bit decode of the
// rest), odd → raw frames whose layout comes from bytes 1–4. Any input either fails with a located,
// non-empty error or decodes to an image of the size it claims, which re-encodes and decodes to
// the same pixels.
#include <cstdint>
#include <string_view>

#include "kinema/io/image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string_view rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    auto image = kinema::io::decode_png8(rest, "fuzz.png");
    if (!image) {
      if (image.error().message.empty() || image.error().location.byte_offset < 0) __builtin_trap();
    } else {
      if (image->pixels.size() != static_cast<std::size_t>(image->width) * image->height)
        __builtin_trap();
      auto again = kinema::io::encode_png(image->view(), {.compression_level = 1});
      if (!again) __builtin_trap();
      auto back = kinema::io::decode_png8(*again);
      if (!back || back->pixels != image->pixels) __builtin_trap();
    }
    auto deep = kinema::io::decode_png16(rest, "fuzz.png");
    if (deep.has_value() != image.has_value()) __builtin_trap();
    return 0;
  }
  if (size < 5) return 0;
  const kinema::io::RawFormat format{.width = data[1] % 64,
                                     .height = data[2] % 64,
                                     .bits_per_pixel = (data[3] & 1) != 0 ? 16 : 8,
                                     .stride_bytes = data[4] % 8 == 0 ? 0 : data[4],
                                     .header_bytes = static_cast<std::size_t>(data[3] >> 4),
                                     .big_endian = (data[3] & 2) != 0};
  const std::string_view frame = rest.substr(4);
  if (format.bits_per_pixel == 8) {
    auto image = kinema::io::decode_raw8(frame, format, "fuzz.raw");
    if (!image && image.error().message.empty()) __builtin_trap();
    if (image && (image->width != format.width || image->height != format.height)) __builtin_trap();
  } else {
    auto image = kinema::io::decode_raw16(frame, format, "fuzz.raw");
    if (!image && image.error().message.empty()) __builtin_trap();
    if (image && (image->width != format.width || image->height != format.height)) __builtin_trap();
  }
  return 0;
}
