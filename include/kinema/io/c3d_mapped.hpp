#pragma once
/// @file
/// Reading a large C3D file without copying it: the file is memory-mapped, its header and
/// parameters are parsed and checked once (as parse_c3d does, with the same messages), and blocks
/// of frames are decoded on demand into buffers the caller owns and reuses. Decoding a whole file
/// this way touches no fresh memory per call, which is what limits the owning reader on a large
/// file (docs/PERFORMANCE.md, "C3D reading").
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>

#include "kinema/core/result.hpp"
#include "kinema/io/c3d.hpp"
#include "kinema/math/types.hpp"

namespace kinema::io {

/// A C3D file mapped read-only into memory, with its metadata parsed. Move-only; the mapping is
/// released by the destructor. The file must not be truncated while it is mapped (the operating
/// system would then fault on the missing pages); files that are not regular files (pipes) are
/// read into memory instead.
class C3dMapped {
 public:
  C3dMapped(C3dMapped&&) noexcept;
  C3dMapped& operator=(C3dMapped&&) noexcept;
  C3dMapped(const C3dMapped&) = delete;
  C3dMapped& operator=(const C3dMapped&) = delete;
  ~C3dMapped();

  /// Everything parse_c3d returns but the data: header fields, groups, parameters, labels,
  /// rates, events, force platforms, rotations' labels and rates, warnings and frame_count. Its
  /// `points`, `residuals`, `camera_masks`, `analog`, `rotations.transforms` and
  /// `rotations.reliabilities` are empty.
  [[nodiscard]] const C3dFile& file() const noexcept;
  /// The number of frames (file().frame_count).
  [[nodiscard]] std::size_t frame_count() const noexcept;
  /// The file's bytes (valid while this object lives).
  [[nodiscard]] std::span<const std::uint8_t> bytes() const noexcept;

  struct Impl;  ///< Private (src/io/c3d_mapped.cpp).

 private:
  explicit C3dMapped(std::unique_ptr<Impl> impl) noexcept;
  friend core::Result<C3dMapped> map_c3d(const std::filesystem::path&, const C3dReadOptions&);
  friend const Impl& mapped_impl(const C3dMapped&) noexcept;
  std::unique_ptr<Impl> impl_;
};

/// Maps `file` and parses its header and parameters. Fails with kIo naming the file when it
/// cannot be opened, read or mapped, and with parse_c3d's kParse errors (same sentences and byte
/// offsets) for a damaged file; the data section's size is checked against its frames here, so
/// that no later decode reads out of bounds. Cost: the header and parameter section only; the
/// data are read by decode_c3d_frames.
[[nodiscard]] core::Result<C3dMapped> map_c3d(const std::filesystem::path& file,
                                              const C3dReadOptions& options = {});

/// Where decode_c3d_frames writes a block of frames. Each span is either empty (that output is
/// skipped, and so is its decoding) or exactly as long as the block needs; layouts as in C3dFile,
/// counted from the block's first frame.
struct C3dFrameBuffers {
  /// frames × point_count(): positions in the file's unit times `C3dDecodeOptions::point_scale`;
  /// NaN where the file marks a sample invalid.
  std::span<math::Vec3> points{};
  std::span<float> residuals{};            ///< frames × point_count(), −1 where invalid.
  std::span<std::uint8_t> camera_masks{};  ///< frames × point_count(), 0 where invalid.
  /// frames × analog_samples_per_frame × analog_count(): scaled values (as C3dFile::analog).
  std::span<double> analog{};
  /// frames × rotations.ratio × rotations.count(): transforms as stored (translation times
  /// `point_scale`).
  std::span<math::Mat4> rotations{};
  std::span<float> rotation_reliabilities{};  ///< Same count: reliabilities as stored.
};

struct C3dDecodeOptions {
  /// Multiplies every point coordinate and rotation translation: 1 keeps the file's unit
  /// (POINT:UNITS); c3d_unit_scale(file().point_units) gives metres. With 1, the values equal
  /// parse_c3d's bit for bit.
  double point_scale = 1.0;
  /// Threads that decode contiguous ranges of at least 512 frames each (the caller's among
  /// them; 0: one per core). Worth it where the buffers are fresh memory, whose first touch
  /// (page faults) then runs in parallel, or for a whole file on an idle machine.
  int threads = 1;
};

/// Decodes frames [first_frame, first_frame + frames) (0-based) of `mapped` into `out`.
/// Preconditions (KINEMA_ASSERT): the range lies within frame_count(), and each non-empty span of
/// `out` has exactly the size its comment gives. Never fails otherwise: map_c3d checked the data
/// section. Allocates nothing (with `options.threads` > 1: starts threads, core::parallel_for);
/// cost: reading the block's bytes once.
void decode_c3d_frames(const C3dMapped& mapped, std::size_t first_frame, std::size_t frames,
                       const C3dFrameBuffers& out, const C3dDecodeOptions& options = {});

}  // namespace kinema::io
