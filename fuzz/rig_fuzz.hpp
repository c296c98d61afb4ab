#pragma once
// Shared body of the rig reader fuzz targets: any bytes either fail with a located, non-empty
// error, or give cameras that validate and survive a JSON and a TOML round trip.
#include <cstdint>
#include <string_view>

#include "kinema/io/rig.hpp"

namespace kinema::fuzz {

template <class Parse>
int fuzz_rig(const std::uint8_t* data, std::size_t size, Parse parse) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto rig = parse(text);
  if (!rig) {
    if (rig.error().message.empty() || rig.error().location.file.empty()) __builtin_trap();
    return 0;
  }
  if (rig->cameras.empty()) __builtin_trap();
  for (const auto& camera : rig->cameras)
    if (!camera.validate()) __builtin_trap();
  const auto json = kinema::io::format_rig_json(*rig);
  if (!json) return 0;  // e.g. an unnamed camera from YAML cannot be written back
  const auto back = kinema::io::parse_rig_json(*json);
  if (!back || back->cameras.size() != rig->cameras.size()) __builtin_trap();
  const auto toml = kinema::io::format_rig_toml(*rig);
  if (!toml) __builtin_trap();
  const auto toml_back = kinema::io::parse_rig_toml(*toml);
  if (!toml_back || toml_back->cameras.size() != rig->cameras.size()) __builtin_trap();
  for (std::size_t i = 0; i < rig->cameras.size(); ++i)
    if (toml_back->cameras[i].name != rig->cameras[i].name) __builtin_trap();
  return 0;
}

}  // namespace kinema::fuzz
