// Fuzzes the TRC reader, strict and tolerant: any bytes either fail with a located, non-empty
// error, or give marker data that formats and reads back (strict) with the same layout and
// occlusions. A file the strict read takes, the tolerant one reads the same, without warnings.
#include <cmath>
#include <cstdint>
#include <string_view>

#include "kinema/io/trc.hpp"

namespace {

// One read's invariants; returns whether it read.
bool check(const kinema::core::Result<kinema::io::TrcData>& trc) {
  if (!trc) {
    if (trc.error().message.empty() || trc.error().location.line < 1) __builtin_trap();
    return false;
  }
  const auto& t = trc->trajectories;
  if (t.positions.size() != t.frame_count() * t.markers.size()) __builtin_trap();
  for (const auto& p : t.positions) {
    if (p.allFinite() == false && !(std::isnan(p.x()) && std::isnan(p.y()) && std::isnan(p.z())))
      __builtin_trap();
  }
  for (const auto& w : trc->warnings) {
    if (w.empty()) __builtin_trap();
  }
  // Marker names the writer refuses (empty after trimming cannot occur; tabs cannot) are fine to
  // skip; anything else must round-trip its layout through a strict read.
  const auto out = kinema::io::format_trc(*trc, {.decimals = 17});
  if (!out) return true;  // e.g. values too large for fixed notation; rates checked
  const auto back = kinema::io::parse_trc(*out);
  if (!back || back->trajectories.markers != t.markers ||
      back->trajectories.frame_count() != t.frame_count() || !back->warnings.empty())
    __builtin_trap();
  for (std::size_t i = 0; i < t.positions.size(); ++i) {
    if (back->trajectories.positions[i].allFinite() != t.positions[i].allFinite()) __builtin_trap();
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto strict = kinema::io::parse_trc(text, "fuzz.trc");
  const auto tolerant = kinema::io::parse_trc(text, "fuzz.trc", {.tolerant = true});
  const bool strict_read = check(strict);
  const bool tolerant_read = check(tolerant);
  if (strict_read) {
    if (!tolerant_read || !tolerant->warnings.empty() ||
        tolerant->trajectories.markers != strict->trajectories.markers ||
        tolerant->trajectories.frame_count() != strict->trajectories.frame_count())
      __builtin_trap();
  }
  return 0;
}
