#include "kinema/io/frame_sources.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "directory.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/file.hpp"
#include "kinema/core/parallel.hpp"

namespace kinema::io {
namespace {

namespace fs = std::filesystem;

// The files of every camera of a directory of cameras, checked to have the same count.
struct CameraFiles {
  std::vector<std::string> cameras;
  std::vector<fs::path> directories;
  std::vector<std::vector<fs::path>> files;  // [camera][frame]
};

core::Result<CameraFiles> list_cameras(const fs::path& dir, const std::string& extension) {
  auto cameras = detail::sorted_directories(dir);
  if (!cameras) return cameras.error();
  if (cameras->empty())
    return core::invalid_argument(
        fmt::format("no camera sub-directories of {} frames", extension.substr(1)),
        {.file = dir.string()});
  CameraFiles out;
  for (const fs::path& c : *cameras) {
    auto files = detail::sorted_files(c, extension);
    if (!files) return files.error();
    if (files->empty())
      return core::invalid_argument(fmt::format("no {} frames", extension), {.file = c.string()});
    if (!out.files.empty() && files->size() != out.files[0].size())
      return core::invalid_argument(fmt::format("{} frames, but camera '{}' has {}", files->size(),
                                                out.cameras[0], out.files[0].size()),
                                    {.file = c.string()});
    out.cameras.push_back(c.filename().string());
    out.directories.push_back(c);
    out.files.push_back(std::move(*files));
  }
  return out;
}

// Frames read from files when asked for; `Decode` turns a file into an 8-bit image.
template <class Decode>
class FileFrames final : public mocap::FrameSource {
 public:
  FileFrames(CameraFiles files, Decode decode)
      : files_(std::move(files)), decode_(std::move(decode)) {}
  const std::vector<std::string>& cameras() const noexcept override { return files_.cameras; }
  std::size_t frame_count() const noexcept override { return files_.files[0].size(); }
  core::Result<void> read(std::size_t camera, std::size_t frame,
                          core::Image8& image) const override {
    KINEMA_ASSERT(camera < files_.files.size() && frame < frame_count(), "frame out of range");
    auto decoded = decode_(files_.files[camera][frame]);
    if (!decoded) return decoded.error();
    image = std::move(*decoded);
    return core::ok();
  }
  std::string describe(std::size_t camera) const override {
    return files_.directories[camera].string();
  }

 private:
  CameraFiles files_;
  Decode decode_;
};

template <class Decode>
std::shared_ptr<const mocap::FrameSource> make_source(CameraFiles files, Decode decode) {
  return std::make_shared<FileFrames<Decode>>(std::move(files), std::move(decode));
}

}  // namespace

core::Result<std::shared_ptr<const mocap::FrameSource>> open_png_directory(const fs::path& dir) {
  auto files = list_cameras(dir, ".png");
  if (!files) return files.error();
  return make_source(std::move(*files), [](const fs::path& file) { return read_png8(file); });
}

core::Result<std::shared_ptr<const mocap::FrameSource>> open_raw_directory(
    const fs::path& dir, const RawFormat& format, const std::string& extension) {
  KINEMA_TRY(format.validate());
  if (format.bits_per_pixel != 8)
    return core::invalid_argument("raw frame sources read 8-bit frames");
  auto files = list_cameras(dir, extension);
  if (!files) return files.error();
  return make_source(std::move(*files),
                     [format](const fs::path& file) -> core::Result<core::Image8> {
                       auto bytes = core::read_file(file);
                       if (!bytes) return bytes.error();
                       return decode_raw8(*bytes, format, file.string());
                     });
}

core::Result<void> write_png_frames(const fs::path& dir, const mocap::FrameSource& frames,
                                    const FrameWriteOptions& options,
                                    const mocap::Progress& progress) {
  const std::size_t n_cameras = frames.cameras().size();
  const std::size_t total = n_cameras * frames.frame_count();
  for (const std::string& c : frames.cameras()) {
    std::error_code ec;
    fs::create_directories(dir / c, ec);
    if (ec)
      return detail::io_error(dir / c,
                              fmt::format("cannot create the directory: {}", ec.message()));
  }
  std::mutex lock;
  std::optional<core::Error> first_error;
  std::atomic<std::size_t> done{0};
  const auto start = std::chrono::steady_clock::now();
  const std::string name = dir.filename().string();
  core::parallel_for(total, options.threads, [&](std::size_t i) {
    const std::size_t c = i % n_cameras;
    const std::size_t f = i / n_cameras;
    core::Image8 image;
    core::Result<void> r = frames.read(c, f, image);
    if (r)
      r = write_png(dir / frames.cameras()[c] / fmt::format("{:06d}.png", f), image.view(),
                    {.compression_level = options.compression_level});
    const std::size_t n = ++done;
    std::lock_guard<std::mutex> guard(lock);
    if (!r && !first_error) first_error = r.error();
    if (progress && (n % std::max<std::size_t>(1, total / 10) == 0 || n == total))
      progress(fmt::format(
          "{} {}/{} ({:.0f} s)", name, n, total,
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
  });
  if (first_error) return *first_error;
  return core::ok();
}

}  // namespace kinema::io
