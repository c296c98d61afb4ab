// Fuzzes the take-manifest reader: any bytes either fail with a located, non-empty error or give a
// manifest that formats and reads back equal.
#include <cstdint>
#include <string_view>

#include "kinema/io/take.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto take = kinema::io::parse_take_manifest(text, "fuzz.json");
  if (!take) {
    if (take.error().message.empty() || take.error().location.file.empty()) __builtin_trap();
    return 0;
  }
  const auto out = kinema::io::format_take_manifest(*take);
  if (!out) __builtin_trap();
  const auto back = kinema::io::parse_take_manifest(*out);
  if (!back || back->frames != take->frames || back->cameras.size() != take->cameras.size() ||
      back->lframe.size() != take->lframe.size() || back->wand_a_m != take->wand_a_m ||
      back->seed != take->seed)
    __builtin_trap();
  return 0;
}
