#include "kinema/mocap/pipeline/detect_frames.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "kinema/core/parallel.hpp"
#include "kinema/mocap/detect/background.hpp"

namespace kinema::mocap {
namespace {

// The first error any thread reports, kept whole (code, message, location).
class FirstError {
 public:
  void set(core::Error e) {
    std::lock_guard<std::mutex> guard(lock_);
    if (!error_) error_ = std::move(e);
  }
  [[nodiscard]] bool any() const {
    std::lock_guard<std::mutex> guard(lock_);
    return error_.has_value();
  }
  [[nodiscard]] core::Error get() const {
    std::lock_guard<std::mutex> guard(lock_);
    return *error_;
  }

 private:
  mutable std::mutex lock_;
  std::optional<core::Error> error_;
};

// The median background of `count` frames spread evenly over camera `camera` of `source`.
core::Result<Subtraction> median_subtraction(const FrameSource& source, std::size_t camera,
                                             const FrameDetectionOptions& options) {
  const std::size_t frames = source.frame_count();
  if (frames == 0)
    return core::invalid_argument("no frames for a background", {.file = source.describe(camera)});
  const std::size_t n =
      std::min<std::size_t>(static_cast<std::size_t>(options.median_frames), frames);
  std::vector<core::Image8> sample(n);
  FirstError error;
  core::parallel_for(n, options.threads, [&](std::size_t i) {
    if (auto r = source.read(camera, i * frames / n, sample[i]); !r) error.set(r.error());
  });
  if (error.any()) return error.get();
  std::vector<core::ImageView8> views;
  views.reserve(n);
  for (const auto& s : sample) views.push_back(s.view());
  auto background = median_background(views);
  if (!background)
    return core::make_error(background.error().code, background.error().message,
                            {.file = source.describe(camera)});
  return prepare_subtraction(*background, options.detect);
}

}  // namespace

std::string_view to_string(BackgroundMode mode) noexcept {
  switch (mode) {
    case BackgroundMode::kMedian:
      return "median";
    case BackgroundMode::kRunning:
      return "running";
    case BackgroundMode::kNone:
      return "none";
  }
  return "unknown";
}

core::Result<BackgroundMode> parse_background_mode(std::string_view name) {
  for (const BackgroundMode m :
       {BackgroundMode::kMedian, BackgroundMode::kRunning, BackgroundMode::kNone})
    if (name == to_string(m)) return m;
  return core::invalid_argument(
      fmt::format("the background is median, running or none, not '{}'", name));
}

core::Result<void> FrameDetectionOptions::validate() const {
  if (detect.threshold < 1 || detect.threshold > 254)
    return core::invalid_argument(fmt::format(
        "threshold must be 1 … 254 grey levels (8-bit frames), not {}", detect.threshold));
  KINEMA_TRY(detect.validate());
  if (median_frames < 1) return core::invalid_argument("median_frames must be at least 1");
  if (!(running_rate > 0.0 && running_rate <= 1.0))
    return core::invalid_argument("running_rate must be in (0, 1]");
  if (running_warmup_frames < 0)
    return core::invalid_argument("running_warmup_frames must not be negative");
  if (threads < 0) return core::invalid_argument("threads must not be negative");
  return core::ok();
}

core::Result<FrameDetections> detect_frames(const FrameSource& frames,
                                            const FrameSource* empty_volume,
                                            const FrameDetectionOptions& options,
                                            const Progress& progress) {
  KINEMA_TRY(options.validate());
  const std::vector<std::string>& cameras = frames.cameras();
  const std::size_t n_cameras = cameras.size();
  const std::size_t n_frames = frames.frame_count();
  if (n_cameras == 0) return core::invalid_argument("the frame source has no cameras");
  if (n_frames == 0)
    return core::invalid_argument("the frame source has no frames", {.file = frames.describe(0)});
  FrameDetections out;
  out.observations.cameras = cameras;
  // Per frame and camera while the threads detect; joined camera by camera at the end.
  std::vector<std::vector<std::vector<Detection>>> found(
      n_frames, std::vector<std::vector<Detection>>(n_cameras));
  std::atomic<std::int64_t> detect_ns{0};
  std::atomic<std::size_t> detections{0}, merged{0}, split_halves{0};
  const auto record = [&](std::size_t f, std::size_t c, const std::vector<Detection>& d) {
    found[f][c] = d;
    detections += d.size();
    // A merged blob is flagged once, or (split) counted by its two halves.
    merged += static_cast<std::size_t>(
        std::count_if(d.begin(), d.end(), [](const Detection& x) { return x.merged; }));
    split_halves += static_cast<std::size_t>(
        std::count_if(d.begin(), d.end(), [](const Detection& x) { return x.split; }));
  };
  const auto timed_detect = [&](const core::Image8& image, DetectScratch& scratch,
                                std::vector<Detection>& d, const Subtraction* s) {
    const auto t0 = std::chrono::steady_clock::now();
    (void)detect_markers(image.view(), options.detect, scratch, d, s);
    detect_ns +=
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count();
  };
  FirstError error;
  for (std::size_t c = 0; c < n_cameras; ++c) {
    std::optional<Subtraction> subtraction;
    if (options.background == BackgroundMode::kMedian) {
      const FrameSource* source = &frames;
      std::size_t source_camera = c;
      if (empty_volume != nullptr) {
        const auto& names = empty_volume->cameras();
        const auto it = std::find(names.begin(), names.end(), cameras[c]);
        if (it == names.end())
          return core::invalid_argument(
              fmt::format("no frames of the empty volume for camera '{}'", cameras[c]),
              {.file = frames.describe(c)});
        source = empty_volume;
        source_camera = static_cast<std::size_t>(it - names.begin());
        if (empty_volume->frame_count() == 0)
          return core::invalid_argument("no frames of the empty volume",
                                        {.file = empty_volume->describe(source_camera)});
      }
      auto s = median_subtraction(*source, source_camera, options);
      if (!s) return s.error();
      subtraction = std::move(*s);
    }
    if (options.background == BackgroundMode::kRunning) {
      // Sequential by nature: each frame is detected against the background learnt so far.
      RunningBackground running;
      std::optional<DetectScratch> scratch;
      std::vector<Detection> d;
      core::Image8 image;
      for (std::size_t f = 0; f < n_frames; ++f) {
        KINEMA_TRY(frames.read(c, f, image));
        if (!scratch) scratch = make_detect_scratch(image.width, image.height, options.detect);
        if (running.frames > 0 && running.frames >= options.running_warmup_frames) {
          const Subtraction s = prepare_subtraction(running.background(), options.detect);
          timed_detect(image, *scratch, d, &s);
        } else {
          timed_detect(image, *scratch, d, nullptr);
        }
        record(f, c, d);
        if (auto u = running.update(image.view(), options.running_rate); !u)
          return core::make_error(u.error().code, u.error().message, {.file = frames.describe(c)});
      }
    } else {
      const Subtraction* levels = subtraction ? &*subtraction : nullptr;
      core::parallel_for(n_frames, options.threads, [&](std::size_t f) {
        // One scratch per thread, sized by the first frame it detects in (it grows if needed).
        thread_local std::optional<DetectScratch> scratch;
        thread_local std::vector<Detection> d;
        thread_local core::Image8 image;
        if (auto r = frames.read(c, f, image); !r) return error.set(r.error());
        if (!scratch) scratch = make_detect_scratch(image.width, image.height, options.detect);
        if (levels != nullptr && (image.width != levels->width || image.height != levels->height))
          return error.set(core::invalid_argument(
              fmt::format("frame {} is {}×{}, the camera's background {}×{}", f, image.width,
                          image.height, levels->width, levels->height),
              {.file = frames.describe(c)}));
        timed_detect(image, *scratch, d, levels);
        record(f, c, d);
      });
    }
    if (error.any()) return error.get();
    if (progress)
      progress(fmt::format("{} ({}/{}): {} frames", cameras[c], c + 1, n_cameras, n_frames));
  }
  out.observations.frames.resize(n_frames);
  for (std::size_t f = 0; f < n_frames; ++f)
    for (std::size_t c = 0; c < n_cameras; ++c)
      append_observations(found[f][c], static_cast<int>(c), out.observations.frames[f]);
  out.images = n_frames * n_cameras;
  out.detections = detections;
  out.merged = merged + split_halves / 2;
  out.detect_seconds = static_cast<double>(detect_ns.load()) * 1e-9;
  return out;
}

}  // namespace kinema::mocap
