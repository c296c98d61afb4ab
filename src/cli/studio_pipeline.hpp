#pragma once
// The image side of the capture pipeline shared by `mocap detect` and `mocap reconstruct`:
// detection over a directory of camera frames, and the reconstruct command's registration.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "rot_commands.hpp"

#include "kinema/core/result.hpp"
#include "kinema/mocap/camera/observation.hpp"
#include "kinema/mocap/detect/detect.hpp"

namespace CLI {
class App;
}

namespace kinema::cli::detail {

/// `requested` threads, or the hardware's count for 0.
inline int thread_count(int requested) {
  if (requested > 0) return requested;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs body(i) for i in [0, n) on `threads` threads (the caller's among them).
template <class Body>
void parallel_for(int n, int threads, Body body) {
  std::atomic<int> next{0};
  const auto work = [&] {
    for (int i = next++; i < n; i = next++) body(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

enum class BackgroundMode { kMedian, kRunning, kNone };

/// "median", "running" or "none"; kInvalidArgument otherwise.
[[nodiscard]] core::Result<BackgroundMode> background_mode(std::string_view name);

struct DirectoryDetections {
  mocap::TakeObservations observations;  ///< Unlabelled; weight = the blob's roundness.
  std::size_t images = 0;
  std::size_t detections = 0;
  std::size_t merged = 0;  ///< Blobs of two touching markers (flagged, or split in two).
  double detect_seconds =
      0.0;  ///< Time in detection proper (not PNG decoding), all threads summed.
};

/// Detects markers in DIR/<camera>/*.png (cameras and frames in name order; every camera needs the
/// same number of frames). Median backgrounds come from `empty_volume`/<camera>/*.png when given
/// (frames of the empty capture volume, as studios record before a take), else from 25 frames
/// spread over the take itself. Progress lines go to `progress`. Fails (kIo, kParse,
/// kInvalidArgument) naming the file or directory.
[[nodiscard]] core::Result<DirectoryDetections> detect_image_directory(
    const std::filesystem::path& dir, BackgroundMode mode, const mocap::DetectOptions& options,
    int threads, std::ostream& progress, const std::filesystem::path& empty_volume = {});

/// Registers `mocap reconstruct` under the `mocap` command.
void add_reconstruct_command(CLI::App& mocap, const CommandContext& context,
                             std::function<int()>& action);
/// Registers `mocap simulate`, `mocap detect` and `mocap reconstruct`.
void add_studio_commands(CLI::App& mocap, const CommandContext& context,
                         std::function<int()>& action);

}  // namespace kinema::cli::detail
