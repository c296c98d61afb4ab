// Fuzzes the reader of kinema's rig JSON (fuzz/rig_fuzz.hpp says what must hold).
#include "rig_fuzz.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return kinema::fuzz::fuzz_rig(data, size, [](std::string_view text) {
    return kinema::io::parse_rig_json(text, "fuzz.json");
  });
}
