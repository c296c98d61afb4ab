#pragma once
// The C3D files of ../shared/data/c3d that the C3D tests walk (c3d_test.cpp, c3d_mapped_test.cpp).
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

namespace kinema::test {

/// Every file under `data`/c3d whose extension is .c3d in any case, sorted.
inline std::vector<std::filesystem::path> every_c3d(const std::filesystem::path& data) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(data / "c3d")) {
    auto ext = e.path().extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (e.is_regular_file() && ext == ".c3d") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace kinema::test
