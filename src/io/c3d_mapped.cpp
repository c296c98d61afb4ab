// Memory-mapped C3D reading: the mapping (POSIX open/fstat/mmap; other inputs read into memory),
// map_c3d, read_c3d on top of it, and block-wise decoding into caller-owned buffers.
#include "kinema/io/c3d_mapped.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#if defined(__unix__) || defined(__APPLE__)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define KINEMA_C3D_MMAP 1
#endif

#include "c3d_decode.hpp"

#include "kinema/core/assert.hpp"
#include "kinema/core/file.hpp"
#include "kinema/core/parallel.hpp"

namespace kinema::io {
namespace {

core::Error io_error(const std::filesystem::path& path, std::string message) {
  return core::make_error(core::ErrorCode::kIo, std::move(message), {.file = path.string()});
}

// A read-only view of a file's bytes: a private mapping of a regular file, or (pipes, devices,
// systems without mmap) the bytes read into memory.
class FileBytes {
 public:
  FileBytes() = default;
  FileBytes(FileBytes&& o) noexcept
      : map_(std::exchange(o.map_, nullptr)),
        size_(std::exchange(o.size_, 0)),
        owned_(std::move(o.owned_)) {}
  FileBytes& operator=(FileBytes&& o) noexcept {
    if (this != &o) {
      release();
      map_ = std::exchange(o.map_, nullptr);
      size_ = std::exchange(o.size_, 0);
      owned_ = std::move(o.owned_);
    }
    return *this;
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  ~FileBytes() { release(); }

  static core::Result<FileBytes> open(const std::filesystem::path& path) {
    FileBytes out;
#if defined(KINEMA_C3D_MMAP)
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
      return io_error(path, fmt::format("cannot open for reading: {}", std::strerror(errno)));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      const int saved = errno;
      ::close(fd);
      return io_error(path, fmt::format("cannot read its size: {}", std::strerror(saved)));
    }
    if (S_ISDIR(st.st_mode)) {
      ::close(fd);
      return io_error(path, "is a directory, not a file");
    }
    if (S_ISREG(st.st_mode) && st.st_size > 0) {
      const auto size = static_cast<std::size_t>(st.st_size);
      void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
      const int saved = errno;
      ::close(fd);  // the mapping keeps the file open
      if (map == MAP_FAILED)
        return io_error(path, fmt::format("cannot map {} bytes: {}", size, std::strerror(saved)));
      // Read front to back: the kernel may read ahead and drop pages behind.
      ::madvise(map, size, MADV_SEQUENTIAL);
      out.map_ = map;
      out.size_ = size;
      return out;
    }
    if (S_ISREG(st.st_mode)) {  // an empty file: no bytes, nothing to map
      ::close(fd);
      return out;
    }
    // A pipe or a device: read from the descriptor already open (closing and opening again would
    // leave a writer on a pipe without a reader for a moment: SIGPIPE on its side).
    std::string owned;
    char buffer[1 << 16];
    for (;;) {
      const ssize_t n = ::read(fd, buffer, sizeof buffer);
      if (n == 0) break;
      if (n < 0) {
        if (errno == EINTR) continue;
        const int saved = errno;
        ::close(fd);
        return io_error(path, fmt::format("cannot read: {}", std::strerror(saved)));
      }
      owned.append(buffer, static_cast<std::size_t>(n));
    }
    ::close(fd);
    out.owned_ = std::move(owned);
    return out;
#else
    auto bytes = core::read_file(path);
    if (!bytes) return bytes.error();
    out.owned_ = std::move(*bytes);
    return out;
#endif
  }

  [[nodiscard]] std::span<const std::uint8_t> bytes() const noexcept {
    if (map_ != nullptr) return {static_cast<const std::uint8_t*>(map_), size_};
    return {reinterpret_cast<const std::uint8_t*>(owned_.data()), owned_.size()};
  }

 private:
  void release() noexcept {
#if defined(KINEMA_C3D_MMAP)
    if (map_ != nullptr) ::munmap(map_, size_);
#endif
    map_ = nullptr;
    size_ = 0;
  }

  void* map_ = nullptr;
  std::size_t size_ = 0;
  std::string owned_;
};

}  // namespace

struct C3dMapped::Impl {
  FileBytes bytes;
  C3dFile file;
  detail::C3dDataLayout layout;
};

const C3dMapped::Impl& mapped_impl(const C3dMapped& mapped) noexcept { return *mapped.impl_; }

C3dMapped::C3dMapped(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
C3dMapped::C3dMapped(C3dMapped&&) noexcept = default;
C3dMapped& C3dMapped::operator=(C3dMapped&&) noexcept = default;
C3dMapped::~C3dMapped() = default;

const C3dFile& C3dMapped::file() const noexcept { return impl_->file; }
std::size_t C3dMapped::frame_count() const noexcept { return impl_->file.frame_count; }
std::span<const std::uint8_t> C3dMapped::bytes() const noexcept { return impl_->bytes.bytes(); }

core::Result<C3dMapped> map_c3d(const std::filesystem::path& file, const C3dReadOptions& options) {
  auto bytes = FileBytes::open(file);
  if (!bytes) return bytes.error();
  auto impl = std::make_unique<C3dMapped::Impl>();
  impl->bytes = std::move(*bytes);
  auto layout = detail::parse_c3d_metadata(impl->bytes.bytes(), file.string(), options, impl->file);
  if (!layout) return layout.error();
  impl->layout = std::move(*layout);
  return C3dMapped(std::move(impl));
}

core::Result<C3dFile> read_c3d(const std::filesystem::path& file, const C3dReadOptions& options) {
  auto bytes = FileBytes::open(file);
  if (!bytes) return bytes.error();
  C3dFile out;
  auto layout = detail::parse_c3d_metadata(bytes->bytes(), file.string(), options, out);
  if (!layout) return layout.error();
  detail::read_c3d_data(out, *layout, bytes->bytes());
  return out;
}

namespace {

// Decodes frames [first_frame, first_frame + frames) into `out` (sizes checked by the caller).
void decode_range(const C3dMapped::Impl& impl, std::size_t first_frame, std::size_t frames,
                  const C3dFrameBuffers& out, double point_scale) {
  const detail::C3dDataLayout& l = impl.layout;
  const auto bytes = impl.bytes.bytes();
  const bool want_points =
      !out.points.empty() || !out.residuals.empty() || !out.camera_masks.empty();
  const bool want_analog = !out.analog.empty();
  if (l.frame_bytes != 0 && frames > 0 && (want_points || want_analog)) {
    math::Vec3* p = out.points.empty() ? nullptr : out.points.data();
    float* r = out.residuals.empty() ? nullptr : out.residuals.data();
    std::uint8_t* m = out.camera_masks.empty() ? nullptr : out.camera_masks.data();
    double* a = out.analog.data();
    const std::uint8_t* q = bytes.data() + l.start + first_frame * l.frame_bytes;
    const auto point = [&](const math::Vec3& position, float residual, std::uint8_t mask) {
      if (p != nullptr) *p++ = position;
      if (r != nullptr) *r++ = residual;
      if (m != nullptr) *m++ = mask;
    };
    const auto value = [&](double v) { *a++ = v; };
    detail::dispatch_c3d(l, [&]<C3dProcessor P, C3dStorage S>() {
      if (want_points && want_analog)
        detail::decode_c3d_kernel<P, S, true, true>(l, q, frames, point_scale, point, value);
      else if (want_points)
        detail::decode_c3d_kernel<P, S, true, false>(l, q, frames, point_scale, point, value);
      else
        detail::decode_c3d_kernel<P, S, false, true>(l, q, frames, point_scale, point, value);
    });
  }
  if (l.rotations > 0 && (!out.rotations.empty() || !out.rotation_reliabilities.empty())) {
    math::Mat4* t = out.rotations.empty() ? nullptr : out.rotations.data();
    float* w = out.rotation_reliabilities.empty() ? nullptr : out.rotation_reliabilities.data();
    detail::dispatch_c3d(l, [&]<C3dProcessor P, C3dStorage>() {
      detail::decode_c3d_rotations<P>(l, bytes, first_frame * l.rotation_ratio,
                                      frames * l.rotation_ratio, point_scale,
                                      [&](const math::Mat4& transform, float reliability) {
                                        if (t != nullptr) *t++ = transform;
                                        if (w != nullptr) *w++ = reliability;
                                      });
    });
  }
}

// The part of `s` that holds frames [first, first + n) at `per_frame` values per frame (empty
// stays empty: a skipped output).
template <class T>
std::span<T> frames_of(std::span<T> s, std::size_t first, std::size_t n, std::size_t per_frame) {
  return s.empty() ? s : s.subspan(first * per_frame, n * per_frame);
}

}  // namespace

void decode_c3d_frames(const C3dMapped& mapped, std::size_t first_frame, std::size_t frames,
                       const C3dFrameBuffers& out, const C3dDecodeOptions& options) {
  const auto& impl = mapped_impl(mapped);
  const detail::C3dDataLayout& l = impl.layout;
  const bool in_file = first_frame <= l.frames && frames <= l.frames - first_frame;
  KINEMA_ASSERT(in_file, "decode_c3d_frames: the frames lie outside the file");
  if (!in_file) return;  // a handler that returns: nothing is written
  const std::size_t points = frames * l.points;
  const std::size_t analog = frames * l.channels * l.samples_per_frame;
  const std::size_t rotations = frames * l.rotation_ratio * l.rotations;
  const auto fits = [](std::size_t size, std::size_t need) { return size == 0 || size == need; };
  const bool sized = fits(out.points.size(), points) && fits(out.residuals.size(), points) &&
                     fits(out.camera_masks.size(), points) && fits(out.analog.size(), analog) &&
                     fits(out.rotations.size(), rotations) &&
                     fits(out.rotation_reliabilities.size(), rotations);
  KINEMA_ASSERT(sized, "decode_c3d_frames: a buffer's size is not the block's count of samples");
  if (!sized) return;
  // Contiguous ranges of frames, one per thread (each at least kMinFrames, so that a small
  // block is not split).
  constexpr std::size_t kMinFrames = 512;
  const std::size_t parts = std::clamp<std::size_t>(
      frames / kMinFrames, 1, static_cast<std::size_t>(core::thread_count(options.threads)));
  if (parts == 1) {
    decode_range(impl, first_frame, frames, out, options.point_scale);
    return;
  }
  const std::size_t analog_per_frame = l.channels * l.samples_per_frame;
  const std::size_t rotations_per_frame = l.rotation_ratio * l.rotations;
  core::parallel_for(parts, static_cast<int>(parts), [&](std::size_t part) {
    const std::size_t begin = frames * part / parts;
    const std::size_t n = frames * (part + 1) / parts - begin;
    const C3dFrameBuffers slice{
        .points = frames_of(out.points, begin, n, l.points),
        .residuals = frames_of(out.residuals, begin, n, l.points),
        .camera_masks = frames_of(out.camera_masks, begin, n, l.points),
        .analog = frames_of(out.analog, begin, n, analog_per_frame),
        .rotations = frames_of(out.rotations, begin, n, rotations_per_frame),
        .rotation_reliabilities =
            frames_of(out.rotation_reliabilities, begin, n, rotations_per_frame)};
    decode_range(impl, first_frame + begin, n, slice, options.point_scale);
  });
}

}  // namespace kinema::io
