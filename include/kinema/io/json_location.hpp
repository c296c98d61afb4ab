#pragma once
/// @file
/// Line and column of a value in JSON text, by JSON Pointer (RFC 6901), for error messages of the
/// JSON readers. nlohmann::json keeps no positions, so this re-reads the text — only on the error
/// path, where cost does not matter.

#include <cstdint>
#include <string_view>

#include "kinema/core/error.hpp"

namespace kinema::io {

/// Where the value at `pointer` (e.g. "/tracks/0/keys/3/t") starts in `text`: its 1-based line
/// and column, with `file` as given. When the pointer is absent (e.g. a missing field), its
/// nearest existing ancestor is located. An empty location if the text is not JSON.
[[nodiscard]] core::SourceLocation locate_json_pointer(std::string_view text,
                                                       std::string_view pointer,
                                                       std::string_view file);

/// Line and column of a byte offset (0-based) in `text`.
[[nodiscard]] core::SourceLocation location_of_offset(std::string_view text, std::size_t offset,
                                                      std::string_view file);

}  // namespace kinema::io
