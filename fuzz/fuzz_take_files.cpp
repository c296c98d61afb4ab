// Fuzzes the readers of a simulated take's own files. Byte 0 selects — even: joints.json, odd:
// visibility.json — the rest is the text. Any bytes either fail with a located, non-empty error, or
// give data of consistent shape that formats and reads back the same.
#include <cstdint>
#include <string_view>

#include "kinema/io/take.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  const auto located = [](const kinema::core::Error& e) {
    return !e.message.empty() && e.location.line >= 1;
  };
  if (data[0] % 2 == 0) {
    const auto joints = kinema::io::parse_joints_json(text, "joints.json");
    if (!joints) {
      if (!located(joints.error())) __builtin_trap();
      return 0;
    }
    if (!joints->validate()) __builtin_trap();
    const auto out = kinema::io::format_joints_json(*joints);
    if (!out) __builtin_trap();
    const auto back = kinema::io::parse_joints_json(*out);
    if (!back || back->markers != joints->markers || back->frame_count() != joints->frame_count())
      __builtin_trap();
    return 0;
  }
  const auto table = kinema::io::parse_visibility_json(text, "visibility.json");
  if (!table) {
    if (!located(table.error())) __builtin_trap();
    return 0;
  }
  if (table->codes.size() != table->frame_count() * table->cameras.size() * table->markers.size())
    __builtin_trap();
  if (table->markers.empty() || table->frame_count() == 0) return 0;  // nothing the writer takes
  const auto out = kinema::io::format_visibility_json(*table);
  if (!out) __builtin_trap();
  const auto back = kinema::io::parse_visibility_json(*out);
  if (!back || back->codes != table->codes) __builtin_trap();
  return 0;
}
