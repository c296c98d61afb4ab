#pragma once
// Locating ../shared/data (real third-party data beside the checkout; present in CI, absent in a
// user's clone). Tests that need it skip with a visible message when it is missing.

#include <cstdlib>
#include <filesystem>
#include <optional>

#include "kinema_test/paths.hpp"

namespace kinema::test {

/// The shared data folder: $KINEMA_SHARED_DATA, else <source>/../shared/data, if it exists.
inline std::optional<std::filesystem::path> shared_data_dir() {
  std::filesystem::path dir;
  if (const char* env = std::getenv("KINEMA_SHARED_DATA"); env != nullptr && *env != '\0') {
    dir = env;
  } else {
    dir = kinema::test::source_dir().parent_path() / "shared" / "data";
  }
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

}  // namespace kinema::test

/// Skips the current test, saying why, when ../shared/data is absent; else binds `var` to it.
#define KINEMA_REQUIRE_SHARED_DATA(var)                                                        \
  const auto var##_optional = ::kinema::test::shared_data_dir();                               \
  if (!var##_optional) {                                                                       \
    GTEST_SKIP() << "../shared/data is absent (a user's clone): skipping this real-data test"; \
  }                                                                                            \
  const std::filesystem::path& var = *var##_optional
