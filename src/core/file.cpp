#include "kinema/core/file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>

namespace kinema::core {
namespace {

Error io_error(const std::filesystem::path& path, const std::string& what) {
  SourceLocation where;
  where.file = path.string();
  return make_error(ErrorCode::kIo, what, where);
}

}  // namespace

Result<std::string> read_file(const std::filesystem::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return io_error(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return io_error(path, fmt::format("cannot open for reading: {}", std::strerror(errno)));
  std::string contents;
  char buffer[1 << 16];
  while (in) {
    in.read(buffer, sizeof buffer);
    contents.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (contents.size() > max_bytes) {
      return io_error(path, fmt::format("is larger than the {} bytes accepted", max_bytes));
    }
  }
  if (in.bad()) return io_error(path, "read failed");
  return contents;
}

Result<void> write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) {
    return io_error(path,
                    fmt::format("cannot write: folder '{}' does not exist", directory.string()));
  }
  std::random_device entropy;
  const std::filesystem::path temporary =
      directory / fmt::format(".{}.{}-{:08x}.tmp", path.filename().string(), ::getpid(), entropy());
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr)
    return io_error(path, fmt::format("cannot create a temporary file: {}", std::strerror(errno)));
  const bool written = std::fwrite(contents.data(), 1, contents.size(), file) == contents.size();
  const bool flushed = std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  const bool closed = std::fclose(file) == 0;
  if (!written || !flushed || !closed) {
    const int saved = errno;
    std::filesystem::remove(temporary, ec);
    return io_error(path, fmt::format("write failed: {}", std::strerror(saved)));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int saved = errno;
    std::filesystem::remove(temporary, ec);
    return io_error(path, fmt::format("cannot replace the file: {}", std::strerror(saved)));
  }
  return ok();
}

}  // namespace kinema::core
