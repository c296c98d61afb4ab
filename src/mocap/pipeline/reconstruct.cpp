#include "kinema/mocap/pipeline/reconstruct.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "kinema/core/parallel.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"

namespace kinema::mocap {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void report(const Progress& progress, std::string_view message) {
  if (progress) progress(message);
}

}  // namespace

std::string_view to_string(MergedBlobs merged) noexcept {
  return merged == MergedBlobs::kSplit ? "split" : "drop";
}

core::Result<MergedBlobs> parse_merged_blobs(std::string_view name) {
  if (name == "split") return MergedBlobs::kSplit;
  if (name == "drop") return MergedBlobs::kDrop;
  return core::invalid_argument(
      fmt::format("merged blobs are split or drop (left out), not '{}'", name));
}

core::Result<void> ReconstructOptions::validate() const {
  if (min_cameras < 2)
    return core::invalid_argument(
        fmt::format("min_cameras must be at least 2 (two rays), not {}", min_cameras));
  if (!(max_reprojection_px > 0.0) || !std::isfinite(max_reprojection_px))
    return core::invalid_argument("max_reprojection_px must be a positive number of pixels");
  if (threads < 0) return core::invalid_argument("threads must not be negative");
  if (marker_set)
    if (auto ok = tracking.validate(); !ok) return ok.error();
  return detection.validate();
}

std::size_t Reconstruction::point_count() const noexcept {
  std::size_t n = 0;
  for (const auto& p : points) n += p.size();
  return n;
}

core::Result<Reconstruction> reconstruct(const CaptureTake& take, const ReconstructOptions& options,
                                         const Progress& progress) {
  KINEMA_TRY(options.validate());
  if (!(take.frame_rate > 0.0) || !std::isfinite(take.frame_rate))
    return core::invalid_argument("the take has no frame rate");
  Reconstruction out;

  // 1. Calibration from the wand and the L-frame.
  report(progress, "calibrating from the wand take");
  const auto t_calibration = std::chrono::steady_clock::now();
  auto wand = to_rig_order(take.wand_observations, take.nominal_rig);
  if (!wand) return wand.error();
  std::vector<ObservationFrame> lframe_frames;
  if (!take.lframe.markers_in_world.empty()) {
    auto lframe = to_rig_order(take.lframe_observations, take.nominal_rig);
    if (!lframe) return lframe.error();
    lframe_frames = std::move(lframe->frames);
  }
  auto calibration = calibrate_wand(take.nominal_rig, wand->frames, take.wand, options.wand,
                                    take.lframe, lframe_frames);
  if (!calibration) {
    core::Error e = calibration.error();
    e.message = "calibration: " + e.message;
    return e;
  }
  out.calibration = std::move(*calibration);
  out.calibration_seconds = seconds_since(t_calibration);
  const std::vector<Camera>& rig = out.calibration.cameras;

  // 2. 2-D markers: detected in the frames when the take has them, else the cameras' blobs.
  TakeObservations observations;
  if (take.images) {
    report(progress, "detecting markers in the images");
    FrameDetectionOptions detection = options.detection;
    detection.detect.split_merged = options.merged == MergedBlobs::kSplit;
    detection.threads = options.threads;
    auto detected = detect_frames(*take.images, take.empty_volume.get(), detection, progress);
    if (!detected) return detected.error();
    observations = detected->observations;
    out.detections = std::move(*detected);
  } else {
    observations = take.blobs;
  }
  auto blobs = to_rig_order(observations, rig);
  if (!blobs) return blobs.error();
  if (take.images) {
    // Blobs still flagged as merged (weight = roundness below DetectOptions::merged_roundness) are
    // two markers at once: their centroid is neither, so they are left out of the matching.
    const double min_roundness = options.detection.detect.merged_roundness;
    for (ObservationFrame& frame : blobs->frames)
      std::erase_if(frame, [&](const Observation& b) { return b.weight < min_roundness; });
  }
  for (ObservationFrame& frame : blobs->frames)
    for (Observation& b : frame) b.weight = 1.0;

  // 3. Correspondence and triangulation, frame by frame (frames in parallel).
  report(progress, "matching and triangulating");
  CorrespondenceOptions matching;
  matching.min_rays = options.min_cameras;
  matching.max_epipolar_px = options.max_reprojection_px;
  matching.max_reprojection_px = options.max_reprojection_px;
  const std::size_t n_frames = blobs->frames.size();
  out.points.assign(n_frames, {});
  out.ghosts_rejected.assign(n_frames, 0);
  const auto t_match = std::chrono::steady_clock::now();
  core::parallel_for(n_frames, options.threads, [&](std::size_t f) {
    const CorrespondenceResult r = match_unlabelled(rig, blobs->frames[f], matching);
    std::vector<math::Vec3>& points = out.points[f];
    for (const MatchedPoint& m : r.points) points.push_back(m.point.point_in_world);
    std::sort(points.begin(), points.end(),
              [](const math::Vec3& a, const math::Vec3& b) { return a.x() < b.x(); });
    out.ghosts_rejected[f] = r.ghosts_rejected;
  });
  out.match_seconds = seconds_since(t_match);

  std::size_t most = 0;
  for (const auto& p : out.points) most = std::max(most, p.size());
  std::vector<std::string> names;
  for (std::size_t i = 0; i < most; ++i) names.push_back(fmt::format("U{}", i + 1));
  out.markers = make_trajectories(std::move(names), n_frames, take.frame_rate);
  for (std::size_t f = 0; f < n_frames; ++f)
    for (std::size_t m = 0; m < out.points[f].size(); ++m) out.markers.at(f, m) = out.points[f][m];

  // 4. Identities, names and gaps: the take's marker set on the generic humanoid.
  if (options.marker_set) {
    report(progress, "tracking, labelling and filling the markers");
    auto model = make_marker_set_model(*options.marker_set);
    if (!model) {
      out.tracking_error = model.error().message;
    } else if (auto tracked = track_take(out.markers, *model, options.tracking); !tracked) {
      out.tracking_error = tracked.error().message;
    } else {
      out.tracked = std::move(*tracked);
    }
  }
  return out;
}

}  // namespace kinema::mocap
