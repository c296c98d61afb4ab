#pragma once
// Where the source and build trees are, for tests and benchmarks that read the bundled examples or
// write scratch files. Defined in a source CMake generates (tests/support/paths.cpp.in), so that
// only that one file holds the absolute paths: every other object is the same in any clone, and a
// clone in another folder hits the compiler cache.

#include <filesystem>

namespace kinema::test {

/// The checkout's root (the folder of the top-level CMakeLists.txt).
const std::filesystem::path& source_dir();
/// The build tree's root.
const std::filesystem::path& binary_dir();

}  // namespace kinema::test
