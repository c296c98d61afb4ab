#pragma once
// Directory listings for the io readers (internal): the one sorted listing that the OpenPose
// reader and the PNG frame directories use.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "kinema/core/error.hpp"
#include "kinema/core/result.hpp"

namespace kinema::io::detail {

/// kIo located at `path`.
inline core::Error io_error(const std::filesystem::path& path, const std::string& message) {
  return core::make_error(core::ErrorCode::kIo, message, {.file = path.string()});
}

/// The entries of `dir` that satisfy `keep(directory_entry)`, sorted by path. kIo at `dir` when it
/// cannot be listed.
template <class Keep>
core::Result<std::vector<std::filesystem::path>> sorted_entries(const std::filesystem::path& dir,
                                                                Keep keep) {
  std::error_code ec;
  std::filesystem::directory_iterator it(dir, ec);
  if (ec) return io_error(dir, fmt::format("cannot list the directory: {}", ec.message()));
  std::vector<std::filesystem::path> out;
  for (; it != std::filesystem::directory_iterator(); it.increment(ec)) {
    if (ec) return io_error(dir, fmt::format("cannot list the directory: {}", ec.message()));
    if (keep(*it)) out.push_back(it->path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

/// Sub-directories of `dir`, sorted.
inline core::Result<std::vector<std::filesystem::path>> sorted_directories(
    const std::filesystem::path& dir) {
  return sorted_entries(dir, [](const std::filesystem::directory_entry& e) {
    std::error_code ec;
    return e.is_directory(ec);
  });
}

/// Regular files of `dir` whose extension is `extension` (".png", ".json"), sorted.
inline core::Result<std::vector<std::filesystem::path>> sorted_files(
    const std::filesystem::path& dir, const std::string& extension) {
  return sorted_entries(dir, [&](const std::filesystem::directory_entry& e) {
    std::error_code ec;
    return e.is_regular_file(ec) && e.path().extension() == extension;
  });
}

}  // namespace kinema::io::detail
