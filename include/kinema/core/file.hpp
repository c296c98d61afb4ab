#pragma once
/// @file
/// Whole-file reads and atomic writes. Every output kinema writes goes through
/// write_file_atomic, so a failure never leaves a half-written file behind.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

#include "kinema/core/result.hpp"

namespace kinema::core {

/// The bytes of a file. Fails (kIo, location = the path) when it cannot be opened or read, or is
/// larger than `max_bytes`.
[[nodiscard]] Result<std::string> read_file(const std::filesystem::path& path,
                                            std::size_t max_bytes = std::size_t{1} << 32);

/// Writes `contents` to a temporary file beside `path` and renames it over `path` (atomic on
/// POSIX file systems: readers see the old file or the new one, never a mix). On failure the
/// temporary file is removed and `path` is untouched. Fails with kIo naming the path.
[[nodiscard]] Result<void> write_file_atomic(const std::filesystem::path& path,
                                             std::string_view contents);

}  // namespace kinema::core
