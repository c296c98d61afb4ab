#pragma once
// Name ↔ enum lookup for the curve module's enums (internal).

#include <fmt/format.h>

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"

namespace kinema::curve::detail {

/// The enum whose name (by position in `names`) is `name`, or a parse error listing the names.
template <class Enum, std::size_t N>
core::Result<Enum> parse_name(std::string_view name, const std::array<std::string_view, N>& names,
                              std::string_view what) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == name) return static_cast<Enum>(i);
  }
  std::string accepted;
  for (std::size_t i = 0; i < N; ++i) accepted += (i > 0 ? ", " : "") + std::string(names[i]);
  return core::parse_error(fmt::format("unknown {} '{}'; use one of {}", what, name, accepted));
}

}  // namespace kinema::curve::detail
