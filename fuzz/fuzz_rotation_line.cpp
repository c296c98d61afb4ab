// Fuzzes the `kinema rot convert` reader: format name + one line of numbers, in every format.
// Input layout: first byte selects the format, second the degrees flag, the rest is the line.
#include <cstdint>
#include <string>
#include <string_view>

#include "kinema/cli/rotation_text.hpp"
#include "kinema/math/quaternion.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  static const char* const kFormats[] = {"quat",      "matrix",    "axis-angle", "rotvec",
                                         "euler:xyz", "euler:ZXZ", "euler:yzy",  "euler:ZYX"};
  const auto format = kinema::cli::parse_rotation_format(kFormats[data[0] % 8]);
  if (!format) __builtin_trap();
  const bool degrees = (data[1] & 1) != 0;
  const std::string_view line(reinterpret_cast<const char*>(data + 2), size - 2);
  const auto q = kinema::cli::parse_rotation(line, format.value(), degrees);
  if (q) {
    // Whatever parses is a unit quaternion, and printing and re-reading it gives it back.
    if (!kinema::math::is_unit(q.value(), 1e-12)) __builtin_trap();
    const std::string text = kinema::cli::format_rotation(q.value(), format.value(), degrees);
    const auto again = kinema::cli::parse_rotation(text, format.value(), degrees);
    if (!again || kinema::math::angular_distance(again.value(), q.value()) > 1e-6) __builtin_trap();
  }
  // The format-name parser too.
  (void)kinema::cli::parse_rotation_format(line);
  return 0;
}
