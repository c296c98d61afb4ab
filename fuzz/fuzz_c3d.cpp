// Fuzzes the C3D reader: any bytes either fail with a located, non-empty error, or give a file
// whose arrays (points, analog values, ROTATION transforms) match its counts, that the writer
// writes (or refuses with a sentence) and that reads back with the same counts.
#include <cstdint>
#include <span>

#include "kinema/io/c3d.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const kinema::io::C3dReadOptions limits{.max_values = std::size_t{1} << 22};
  const auto c3d = kinema::io::parse_c3d(std::span(data, size), "fuzz.c3d", limits);
  if (!c3d) {
    if (c3d.error().message.empty() || c3d.error().location.byte_offset < 0) __builtin_trap();
    return 0;
  }
  if (c3d->points.size() != c3d->frame_count * c3d->point_count() ||
      c3d->analog.size() != c3d->frame_count * c3d->analog_count() *
                                static_cast<std::size_t>(c3d->analog_samples_per_frame) ||
      c3d->rotations.transforms.size() != c3d->frame_count *
                                              static_cast<std::size_t>(c3d->rotations.ratio) *
                                              c3d->rotations.count() ||
      c3d->rotations.reliabilities.size() != c3d->rotations.transforms.size())
    __builtin_trap();
  if (c3d->frame_count > 100000) return 0;  // frames without data: nothing more to check
  const auto bytes = kinema::io::format_c3d(*c3d);
  if (!bytes) {
    if (bytes.error().message.empty()) __builtin_trap();
    return 0;
  }
  const auto back = kinema::io::parse_c3d(
      std::span(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()), "back.c3d");
  if (!back || back->frame_count != c3d->frame_count || back->point_count() != c3d->point_count() ||
      back->analog_count() != c3d->analog_count() ||
      back->rotations.transforms.size() != c3d->rotations.transforms.size())
    __builtin_trap();
  return 0;
}
