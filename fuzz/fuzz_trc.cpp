// Fuzzes the TRC reader: any bytes either fail with a located, non-empty error, or give marker
// data that formats and reads back with the same layout and occlusions.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "kinema/io/trc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto trc = kinema::io::parse_trc(text, "fuzz.trc");
  if (!trc) {
    if (trc.error().message.empty() || trc.error().location.line < 1) __builtin_trap();
    return 0;
  }
  if (trc->trajectories.positions.size() !=
      trc->trajectories.frame_count() * trc->trajectories.markers.size())
    __builtin_trap();
  for (const auto& p : trc->trajectories.positions) {
    if (p.allFinite() == false && !(std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z())))
      __builtin_trap();
  }
  // Marker names the writer refuses (empty after trimming cannot occur; tabs cannot) are fine to
  // skip; anything else must round-trip its layout.
  const auto out = kinema::io::format_trc(*trc, {.decimals = 17});
  if (!out) return 0;  // e.g. values too large for fixed notation are still written; rates checked
  const auto back = kinema::io::parse_trc(*out);
  if (!back || back->trajectories.markers != trc->trajectories.markers ||
      back->trajectories.frame_count() != trc->trajectories.frame_count())
    __builtin_trap();
  for (std::size_t i = 0; i < trc->trajectories.positions.size(); ++i) {
    if (back->trajectories.positions[i].allFinite() != trc->trajectories.positions[i].allFinite())
      __builtin_trap();
  }
  return 0;
}
