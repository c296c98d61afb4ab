#include "kinema/mocap/pipeline/triangulate_take.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "kinema/mocap/triangulate/correspondence.hpp"

namespace kinema::mocap {
namespace {

// A reconstructed point into the trajectories and the statistics; `camera_of(k)` names the rig
// camera of its k-th kept observation.
template <class CameraOf>
void record(TriangulatedTake& out, std::size_t frame, std::size_t marker,
            const TriangulatedPoint& point, CameraOf camera_of) {
  out.markers.at(frame, marker) = point.point_in_world;
  ++out.points_per_marker[marker];
  out.cameras_used += point.used.size();
  for (std::size_t k = 0; k < point.used.size(); ++k) {
    CameraUse& use = out.cameras[static_cast<std::size_t>(camera_of(k))];
    use.reprojection_sum_px += point.reprojection_px[k];
    ++use.observations_used;
  }
  out.reprojection_px.push_back(point.mean_reprojection_px);
}

// Unlabelled blobs: each frame's points by the correspondence search, sorted by x.
std::vector<std::vector<MatchedPoint>> match_frames(std::span<const Camera> rig,
                                                    const TakeObservations& obs,
                                                    const TriangulationOptions& options,
                                                    TriangulatedTake& out,
                                                    std::vector<ObservationFrame>& used_blobs) {
  CorrespondenceOptions matching;
  matching.min_rays = options.min_cameras;
  matching.triangulation = options;
  if (std::isfinite(options.max_reprojection_px)) {
    matching.max_reprojection_px = options.max_reprojection_px;
    matching.max_epipolar_px = options.max_reprojection_px;
  }
  std::vector<std::vector<MatchedPoint>> frames;
  for (const ObservationFrame& frame : obs.frames) {
    ObservationFrame blobs;
    for (const Observation& p : frame)
      if (p.weight >= options.min_weight) blobs.push_back(p);
    CorrespondenceResult r = match_unlabelled(rig, blobs, matching);
    std::sort(r.points.begin(), r.points.end(), [](const auto& a, const auto& b) {
      return a.point.point_in_world.x() < b.point.point_in_world.x();
    });
    out.ghosts_rejected += static_cast<std::size_t>(r.ghosts_rejected);
    out.unmatched_blobs += r.unmatched.size();
    frames.push_back(std::move(r.points));
    used_blobs.push_back(std::move(blobs));
  }
  return frames;
}

}  // namespace

core::Result<void> TakeTriangulationOptions::validate() const {
  if (!(frame_rate >= 0.0) || !std::isfinite(frame_rate))
    return core::invalid_argument("frame_rate must be a positive number of frames per second");
  return triangulation.validate();
}

std::size_t TriangulatedTake::gaps() const noexcept {
  return markers.frame_count() * markers.markers.size() - points();
}

double TriangulatedTake::mean_reprojection_px() const noexcept {
  if (reprojection_px.empty()) return 0.0;
  return std::accumulate(reprojection_px.begin(), reprojection_px.end(), 0.0) /
         static_cast<double>(reprojection_px.size());
}

double TriangulatedTake::median_reprojection_px() const {
  if (reprojection_px.empty()) return 0.0;
  std::vector<double> v = reprojection_px;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  if (v.size() % 2 == 1) return *mid;
  return 0.5 * (*mid + *std::max_element(v.begin(), mid));
}

double TriangulatedTake::mean_cameras_used() const noexcept {
  return reprojection_px.empty()
             ? 0.0
             : static_cast<double>(cameras_used) / static_cast<double>(reprojection_px.size());
}

core::Result<TriangulatedTake> triangulate_take(std::span<const Camera> rig,
                                                const TakeObservations& observations,
                                                const TakeTriangulationOptions& options) {
  KINEMA_TRY(options.validate());
  const double fps = options.frame_rate > 0.0 ? options.frame_rate : observations.frame_rate;
  if (!(fps > 0.0)) return core::invalid_argument("the observations give no frame rate");
  auto obs = to_rig_order(observations, rig);
  if (!obs) return obs.error();
  const TriangulationOptions& t = options.triangulation;
  TriangulatedTake out;
  out.unlabelled = !obs->labelled();
  out.cameras.resize(rig.size());
  const std::size_t n_frames = obs->frame_count();
  std::vector<std::vector<MatchedPoint>> matched;
  std::vector<ObservationFrame> blobs;
  std::vector<std::string> names = obs->markers;
  if (out.unlabelled) {
    matched = match_frames(rig, *obs, t, out, blobs);
    std::size_t most = 0;
    for (const auto& points : matched) most = std::max(most, points.size());
    for (std::size_t i = 0; i < most; ++i) names.push_back(fmt::format("U{}", i + 1));
  }
  out.points_per_marker.assign(names.size(), 0);
  out.markers = make_trajectories(std::move(names), n_frames, fps);
  const std::size_t n_markers = out.markers.markers.size();
  std::vector<std::vector<Observation>> by_marker(obs->markers.size());
  for (std::size_t f = 0; f < n_frames; ++f) {
    if (out.unlabelled) {
      for (std::size_t m = 0; m < matched[f].size(); ++m) {
        const MatchedPoint& p = matched[f][m];
        record(out, f, m, p.point, [&](std::size_t k) {
          return blobs[f][static_cast<std::size_t>(p.blobs[k])].camera;
        });
      }
      continue;
    }
    for (auto& v : by_marker) v.clear();
    for (const Observation& p : obs->frames[f])
      if (p.weight >= t.min_weight) by_marker[static_cast<std::size_t>(p.marker)].push_back(p);
    for (std::size_t m = 0; m < n_markers; ++m) {
      const std::vector<Observation>& views = by_marker[m];
      if (views.size() < static_cast<std::size_t>(t.min_cameras)) {
        ++out.gaps_too_few_cameras;
        continue;
      }
      const TriangulatedPoint point = triangulate(rig, views, t);
      if (point.status != TriangulationStatus::kOk) {
        ++(point.status == TriangulationStatus::kTooFewCameras ? out.gaps_too_few_cameras
                                                               : out.gaps_degenerate);
        continue;
      }
      record(out, f, m, point,
             [&](std::size_t k) { return views[static_cast<std::size_t>(point.used[k])].camera; });
    }
  }
  return out;
}

}  // namespace kinema::mocap
