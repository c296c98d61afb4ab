// Fuzzes the marker-set reader: any bytes either fail with a located, non-empty error or give a
// set that formats and reads back with the same markers.
#include <cstdint>
#include <string_view>

#include "kinema/io/marker_set_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto set = kinema::io::parse_marker_set_json(text, "fuzz.json");
  if (!set) {
    if (set.error().message.empty() || set.error().location.file.empty()) __builtin_trap();
    return 0;
  }
  const auto back = kinema::io::parse_marker_set_json(kinema::io::format_marker_set_json(*set));
  if (!back || back->markers.size() != set->markers.size() || back->diameter_m != set->diameter_m)
    __builtin_trap();
  for (std::size_t i = 0; i < set->markers.size(); ++i)
    if (back->markers[i].name != set->markers[i].name ||
        back->markers[i].offset_in_body != set->markers[i].offset_in_body)
      __builtin_trap();
  return 0;
}
