// Fuzzes the OpenSim setup readers: byte 0 even — an IK setup, odd — a Scale setup; the rest is the
// file. Any bytes either fail with a non-empty error or read.
#include <cstdint>
#include <string_view>

#include "kinema/io/osim_setup.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  if (data[0] % 2 == 0) {
    const auto s = kinema::io::parse_osim_ik_setup(text, "fuzz_ik.xml");
    if (!s && s.error().message.empty()) __builtin_trap();
  } else {
    const auto s = kinema::io::parse_osim_scale_setup(text, "fuzz_scale.xml");
    if (!s && s.error().message.empty()) __builtin_trap();
  }
  return 0;
}
