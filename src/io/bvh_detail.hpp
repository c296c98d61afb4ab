#pragma once
// Private to io: what the BVH reader (bvh_read.cpp) and writer (bvh_write.cpp) share.
#include <algorithm>
#include <string_view>

#include "kinema/math/types.hpp"

namespace kinema::io::detail {

/// Radians per degree, as the reader multiplies channel values by it. Degrees are written as
/// radians / kBvhDegToRad rather than math::degrees(radians): a division and a multiplication by
/// the reciprocal can differ in the last bit, and written files stay as they were.
inline constexpr double kBvhDegToRad = math::radians(1.0);

/// The blanks the reader skips (and trims from names).
[[nodiscard]] inline bool is_bvh_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/// A name BVH can carry: not empty, no braces, no control characters but tabs, no whitespace at
/// either end (the reader trims it).
[[nodiscard]] inline bool writable_name(std::string_view name) {
  if (name.empty() || is_bvh_space(name.front()) || is_bvh_space(name.back())) return false;
  return std::none_of(name.begin(), name.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return c == '{' || c == '}' || (u < 0x20 && c != '\t') || u == 0x7f;
  });
}

}  // namespace kinema::io::detail
