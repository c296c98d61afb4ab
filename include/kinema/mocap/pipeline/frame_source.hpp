#pragma once
/// @file
/// Camera frames for the capture pipeline: the seam between where frames come from (a directory
/// of PNG files or raw sensor dumps — io/frame_sources.hpp —, frames rendered by the virtual
/// studio — mocap/pipeline/simulate_capture.hpp —, a live camera) and the detection that reads
/// them (mocap/pipeline/detect_frames.hpp). A virtual interface: frame sources are plug-ins
/// (a plug-in seam: docs/architecture.md, "API shape"), each owning what it needs.
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "kinema/core/image.hpp"
#include "kinema/core/result.hpp"

namespace kinema::mocap {

/// Grey 8-bit frames of several cameras, the same number per camera, read on request.
class FrameSource {
 public:
  FrameSource() = default;
  FrameSource(const FrameSource&) = delete;
  FrameSource& operator=(const FrameSource&) = delete;
  virtual ~FrameSource() = default;

  /// The cameras' names, in the source's order (matched to a rig's by name).
  [[nodiscard]] virtual const std::vector<std::string>& cameras() const noexcept = 0;
  /// Frames per camera.
  [[nodiscard]] virtual std::size_t frame_count() const noexcept = 0;
  /// Reads frame `frame` of camera `camera` (indices in range: a broken contract otherwise) into
  /// `image`, replacing its size and pixels. Must be safe to call from several threads at once.
  /// Fails (kIo, kParse, …) with the error located at what was read.
  [[nodiscard]] virtual core::Result<void> read(std::size_t camera, std::size_t frame,
                                                core::Image8& image) const = 0;
  /// Where a camera's frames come from, for messages (e.g. its directory).
  [[nodiscard]] virtual std::string describe(std::size_t camera) const = 0;
};

/// Progress lines of a long pipeline step (one sentence each, no newline), e.g. for a command's
/// stderr. May be empty: nothing is reported. Calls never overlap (the pipeline calls it from one
/// thread at a time).
using Progress = std::function<void(std::string_view message)>;

}  // namespace kinema::mocap
