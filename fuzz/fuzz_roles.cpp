// Fuzzes the role-override reader: any bytes either fail with a located, non-empty error or give
// overrides that format and read back to the same roles and joints.
#include <cstdint>
#include <string_view>

#include "kinema/io/humanoid_roles_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto overrides = kinema::io::parse_role_overrides_json(text, "fuzz.json");
  if (!overrides) {
    if (overrides.error().message.empty() || overrides.error().location.file.empty())
      __builtin_trap();
    return 0;
  }
  const auto once = kinema::io::format_role_overrides_json(*overrides);
  const auto back = kinema::io::parse_role_overrides_json(once);
  if (!back || kinema::io::format_role_overrides_json(*back) != once) __builtin_trap();
  return 0;
}
