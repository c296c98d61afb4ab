#pragma once
// Private to io: the C3D byte orders and float formats (Intel, DEC, MIPS), shared by the reader
// and the writer. Every load is bounds-checked by its caller.
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <span>

#include "kinema/io/c3d.hpp"

namespace kinema::io::detail {

inline constexpr std::size_t kC3dBlock = 512;
inline constexpr std::uint8_t kC3dKey = 0x50;
/// The parameter section's processor codes.
inline constexpr std::uint8_t kC3dIntelCode = 84;
inline constexpr std::uint8_t kC3dDecCode = 85;
inline constexpr std::uint8_t kC3dMipsCode = 86;

template <C3dProcessor P>
inline std::uint16_t load_u16(const std::uint8_t* p) noexcept {
  if constexpr (P == C3dProcessor::kMips)
    return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
  else
    return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

template <C3dProcessor P>
inline std::int16_t load_i16(const std::uint8_t* p) noexcept {
  return static_cast<std::int16_t>(load_u16<P>(p));
}

// DEC VAX F floats: the two 16-bit halves are swapped relative to a little-endian IEEE float and
// the exponent is biased by 2 more (the value is a quarter of the IEEE reading). Zero has a zero
// exponent; VAX has no subnormals, so those bit patterns read as 0.
template <C3dProcessor P>
inline float load_f32(const std::uint8_t* p) noexcept {
  std::array<std::uint8_t, 4> c{};
  if constexpr (P == C3dProcessor::kIntel) {
    c = {p[0], p[1], p[2], p[3]};
  } else if constexpr (P == C3dProcessor::kMips) {
    c = {p[3], p[2], p[1], p[0]};
  } else {
    c = {p[2], p[3], p[0], p[1]};
    if ((c[3] & 0x7f) == 0 && (c[2] & 0x80) == 0) return 0.0f;
  }
  const std::uint32_t bits =
      static_cast<std::uint32_t>(c[0]) | (static_cast<std::uint32_t>(c[1]) << 8) |
      (static_cast<std::uint32_t>(c[2]) << 16) | (static_cast<std::uint32_t>(c[3]) << 24);
  const float value = std::bit_cast<float>(bits);
  if constexpr (P == C3dProcessor::kDec) return value * 0.25f;
  return value;
}

/// Runtime dispatch of the loads, for the header and the parameter section.
struct C3dBytes {
  std::span<const std::uint8_t> bytes;
  C3dProcessor processor = C3dProcessor::kIntel;

  [[nodiscard]] bool has(std::size_t offset, std::size_t count) const noexcept {
    return offset <= bytes.size() && count <= bytes.size() - offset;
  }
  [[nodiscard]] std::uint8_t u8(std::size_t o) const noexcept { return bytes[o]; }
  [[nodiscard]] std::int8_t i8(std::size_t o) const noexcept {
    return static_cast<std::int8_t>(bytes[o]);
  }
  [[nodiscard]] std::uint16_t u16(std::size_t o) const noexcept {
    return processor == C3dProcessor::kMips ? load_u16<C3dProcessor::kMips>(&bytes[o])
                                            : load_u16<C3dProcessor::kIntel>(&bytes[o]);
  }
  [[nodiscard]] std::int16_t i16(std::size_t o) const noexcept {
    return static_cast<std::int16_t>(u16(o));
  }
  [[nodiscard]] float f32(std::size_t o) const noexcept {
    switch (processor) {
      case C3dProcessor::kIntel:
        return load_f32<C3dProcessor::kIntel>(&bytes[o]);
      case C3dProcessor::kDec:
        return load_f32<C3dProcessor::kDec>(&bytes[o]);
      case C3dProcessor::kMips:
        return load_f32<C3dProcessor::kMips>(&bytes[o]);
    }
    return 0.0f;
  }
};

}  // namespace kinema::io::detail
