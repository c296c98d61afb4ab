#pragma once
/// @file
/// Parsing the names of enums that files and the command line spell out: `parse_enum` finds the
/// value whose `to_string` is a given name (the convention of docs/architecture.md, "API shape":
/// `to_string(E) → std::string_view` beside `parse_<enum>(std::string_view) → Result<E>`).

#include <array>
#include <cstddef>
#include <span>
#include <string_view>

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"

namespace kinema::core {

/// kParse: "unknown <what> '<name>'; use one of <names, comma-separated>".
[[nodiscard]] Error unknown_name_error(std::string_view what, std::string_view name,
                                       std::span<const std::string_view> names);

/// The value of `values` whose `to_string` (found by argument-dependent lookup) is `name`;
/// unknown_name_error otherwise. O(N) comparisons.
template <class Enum, std::size_t N>
[[nodiscard]] Result<Enum> parse_enum(std::string_view name, const std::array<Enum, N>& values,
                                      std::string_view what) {
  std::array<std::string_view, N> names{};
  for (std::size_t i = 0; i < N; ++i) {
    names[i] = to_string(values[i]);
    if (names[i] == name) return values[i];
  }
  return unknown_name_error(what, name, names);
}

}  // namespace kinema::core
