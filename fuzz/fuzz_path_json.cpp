// Fuzzes the path JSON reader: any bytes either fail with a located error, or give a path whose
// sampled frames are finite unit rotations.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "kinema/io/path_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto spec = kinema::io::parse_path_json(text, "fuzz.json");
  if (!spec) {
    if (spec.error().message.empty()) __builtin_trap();
    return 0;
  }
  const auto frames = kinema::io::sample_frames(*spec, 16);
  if (!frames) return 0;
  for (const auto& f : *frames) {
    if (!f.rotation.coeffs().allFinite() || std::abs(f.rotation.norm() - 1.0) > 1e-9)
      __builtin_trap();
  }
  return 0;
}
