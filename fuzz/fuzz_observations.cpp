// Fuzzes the 2-D observation readers. Byte 0 selects the format — even: kinema's observation
// JSON, odd: one OpenPose file — the rest is the text. Any bytes either fail with a located,
// non-empty error, or give observations that validate and write and read back.
#include <cstdint>
#include <string_view>

#include "kinema/io/observations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 1) {
    const auto people = kinema::io::parse_openpose_json(text, "fuzz.json");
    if (!people && (people.error().message.empty() || people.error().location.file.empty()))
      __builtin_trap();
    return 0;
  }
  const auto obs = kinema::io::parse_observations_json(text, "fuzz.json");
  if (!obs) {
    if (obs.error().message.empty() || obs.error().location.line < 1) __builtin_trap();
    return 0;
  }
  if (!obs->validate()) __builtin_trap();
  const auto out = kinema::io::format_observations_json(*obs);
  if (!out) __builtin_trap();
  const auto back = kinema::io::parse_observations_json(*out);
  if (!back || back->frames.size() != obs->frames.size() || back->markers != obs->markers)
    __builtin_trap();
  for (std::size_t f = 0; f < obs->frames.size(); ++f)
    if (back->frames[f].size() != obs->frames[f].size()) __builtin_trap();
  return 0;
}
