#pragma once
/// @file
/// Camera frames on disk as mocap::FrameSource (mocap/pipeline/frame_source.hpp): a directory of
/// cameras — DIR/<camera>/ holding one file per frame, cameras and frames in name order — of PNG
/// files or of headerless raw sensor dumps; and any frame source written as such a directory of
/// PNG files. Pixels as io/image.hpp reads them (stored values, 8-bit grey).
#include <filesystem>
#include <memory>
#include <string>

#include "kinema/core/result.hpp"
#include "kinema/io/image.hpp"
#include "kinema/mocap/pipeline/frame_source.hpp"

namespace kinema::io {

/// The frames of DIR/<camera>/*.png (camera names: the sub-directories'). Every camera needs the
/// same number of frames; they are read (read_png8) when asked for, from any thread. Fails with
/// kIo (unreadable directory) or kInvalidArgument (no camera sub-directory, a camera without
/// frames, cameras with different frame counts), located at the directory.
[[nodiscard]] core::Result<std::shared_ptr<const mocap::FrameSource>> open_png_directory(
    const std::filesystem::path& dir);

/// The frames of DIR/<camera>/*`extension`, each a raw frame of `format` (8 bits per pixel;
/// decode_raw8). Fails like open_png_directory, and with kInvalidArgument for a bad format.
[[nodiscard]] core::Result<std::shared_ptr<const mocap::FrameSource>> open_raw_directory(
    const std::filesystem::path& dir, const RawFormat& format,
    const std::string& extension = ".raw");

struct FrameWriteOptions {
  int compression_level = 1;  ///< zlib level of the PNG files (1: fast, for takes of many frames).
  int threads = 0;            ///< 0: the hardware's count.
};

/// Writes every frame of `frames` as DIR/<camera>/NNNNNN.png (the frame index, six digits; each
/// file atomically), frames read and written on `threads` threads; a progress line
/// ("<dir name> n/total (s)") after every tenth. Fails with the first error of a read or a write.
[[nodiscard]] core::Result<void> write_png_frames(const std::filesystem::path& dir,
                                                  const mocap::FrameSource& frames,
                                                  const FrameWriteOptions& options = {},
                                                  const mocap::Progress& progress = {});

}  // namespace kinema::io
