// Fuzzes the calibration input readers. Byte 0 selects — 0: known points, 1: planar views,
// 2: an L-frame file (mod 3) — the rest is the JSON. Any bytes either fail with a located,
// non-empty error, or give input of consistent shape.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "kinema/io/calibration_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto located = [](const kinema::core::Error& e) {
    return !e.message.empty() && e.location.line >= 1;
  };
  switch (data[0] % 3) {
    case 0: {
      const auto in = kinema::io::parse_known_points_json(text, "fuzz.json");
      if (!in) {
        if (!located(in.error())) __builtin_trap();
      } else if (in->world.size() != in->pixels.size() || in->width <= 0 || in->height <= 0) {
        __builtin_trap();
      }
      break;
    }
    case 1: {
      const auto in = kinema::io::parse_planar_views_json(text, "fuzz.json");
      if (!in) {
        if (!located(in.error())) __builtin_trap();
        break;
      }
      for (const auto& v : in->views)
        if (v.pixels.size() != in->board.size()) __builtin_trap();
      for (const auto& p : in->board)
        if (p.z() != 0.0 || !p.allFinite()) __builtin_trap();
      break;
    }
    default: {
      const auto in = kinema::io::parse_lframe_json(text, "dir/fuzz.json");
      if (!in) {
        if (!located(in.error())) __builtin_trap();
      } else if (in->markers_in_world.size() < 3 || in->markers_in_world.size() > 8) {
        __builtin_trap();
      }
      break;
    }
  }
  return 0;
}
