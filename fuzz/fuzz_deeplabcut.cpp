// Fuzzes the DeepLabCut CSV reader. Byte 0 picks the individual (0–3) of a multi-animal file;
// the rest is the text. Any bytes either fail with a located, non-empty error, or give one
// camera's labelled observations that validate and write as kinema's observation JSON.
#include <cstdint>
#include <string_view>

#include "kinema/io/deeplabcut.hpp"
#include "kinema/io/observations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto obs =
      kinema::io::parse_deeplabcut_csv(text, "cam", "fuzz.csv", {.individual = data[0] % 4});
  if (!obs) {
    if (obs.error().message.empty() || obs.error().location.file != "fuzz.csv" ||
        obs.error().location.line < 1)
      __builtin_trap();
    return 0;
  }
  if (obs->cameras.size() != 1 || obs->markers.empty() || !obs->validate()) __builtin_trap();
  for (const auto& frame : obs->frames)
    for (const auto& p : frame)
      if (p.camera != 0 || !p.pixel.allFinite() || !(p.weight >= 0.0)) __builtin_trap();
  if (!kinema::io::format_observations_json(*obs)) __builtin_trap();
  return 0;
}
