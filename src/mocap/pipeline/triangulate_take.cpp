#include "kinema/mocap/pipeline/triangulate_take.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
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

// One labelled point to triangulate: its frame, marker and views (weight ≥ min_weight).
struct PointViews {
  std::size_t frame = 0;
  std::size_t marker = 0;
  std::vector<Observation> views;
};

// The labelled points with at least min_cameras views; the others counted as gaps.
std::vector<PointViews> labelled_points(const TakeObservations& obs, const TriangulationOptions& t,
                                        TriangulatedTake& out) {
  std::vector<PointViews> points;
  std::vector<std::vector<Observation>> by_marker(obs.markers.size());
  for (std::size_t f = 0; f < obs.frame_count(); ++f) {
    for (auto& v : by_marker) v.clear();
    for (const Observation& p : obs.frames[f])
      if (p.weight >= t.min_weight) by_marker[static_cast<std::size_t>(p.marker)].push_back(p);
    for (std::size_t m = 0; m < by_marker.size(); ++m) {
      if (by_marker[m].size() < static_cast<std::size_t>(t.min_cameras)) {
        ++out.gaps_too_few_cameras;
        continue;
      }
      points.push_back({.frame = f, .marker = m, .views = by_marker[m]});
    }
  }
  return points;
}

// Reprojection error of an observation at `x` (pixels; infinite behind the camera).
double residual(std::span<const Camera> rig, const Observation& o, const math::Vec3& x) {
  const Projection p = project(rig[static_cast<std::size_t>(o.camera)], x);
  return p.in_front ? (p.pixel - o.pixel).norm() : std::numeric_limits<double>::infinity();
}

// The automatic threshold: passes over (a sample of) the points, each triangulating with the
// previous pass's threshold and estimating the next from the residuals of every view, kept or
// dropped, at the new points. The first pass starts from the floor, so that each point is cut down
// to its most consistent views (the greedy loop drops the worst first): the estimate then grows
// from the noise of agreeing views instead of shrinking from residuals that a bad camera has spread
// over every view of a fit to all of them.
double estimate_threshold(std::span<const Camera> rig, const std::vector<PointViews>& points,
                          TriangulationOptions t, const AutomaticThresholdOptions& automatic,
                          int& passes) {
  const std::size_t cap = static_cast<std::size_t>(automatic.max_sample_points);
  const std::size_t stride = std::max<std::size_t>(1, (points.size() + cap - 1) / cap);
  t.selection = RobustSelection::kGreedy;
  double threshold = automatic.min_threshold_px;
  std::vector<double> residuals;
  for (passes = 0; passes < automatic.max_passes;) {
    t.max_reprojection_px = threshold;
    residuals.clear();
    for (std::size_t i = 0; i < points.size(); i += stride) {
      const TriangulatedPoint p = triangulate(rig, points[i].views, t);
      if (p.status != TriangulationStatus::kOk) continue;
      for (const Observation& o : points[i].views)
        residuals.push_back(residual(rig, o, p.point_in_world));
    }
    const double next = robust_threshold_px(residuals, automatic);
    ++passes;
    const bool settled = std::abs(next - threshold) <= 0.01 * threshold;
    threshold = next;
    if (settled || !std::isfinite(next)) break;
  }
  return threshold;
}

// The labelled points with threshold `t`: trajectories, per-camera use and residuals.
void triangulate_points(std::span<const Camera> rig, const std::vector<PointViews>& points,
                        const TriangulationOptions& t, TriangulatedTake& out,
                        std::vector<std::vector<double>>& residuals) {
  for (const PointViews& v : points) {
    for (const Observation& o : v.views)
      ++out.cameras[static_cast<std::size_t>(o.camera)].observations;
    const TriangulatedPoint point = triangulate(rig, v.views, t);
    if (point.status != TriangulationStatus::kOk) {
      ++(point.status == TriangulationStatus::kTooFewCameras ? out.gaps_too_few_cameras
                                                             : out.gaps_degenerate);
      continue;
    }
    record(out, v.frame, v.marker, point,
           [&](std::size_t k) { return v.views[static_cast<std::size_t>(point.used[k])].camera; });
    for (const Observation& o : v.views)
      residuals[static_cast<std::size_t>(o.camera)].push_back(
          residual(rig, o, point.point_in_world));
  }
}

// Per-camera medians and the warnings for cameras whose median exceeds the threshold.
void camera_statistics(std::span<const Camera> rig, const TakeTriangulationOptions& options,
                       const std::vector<std::vector<double>>& residuals, TriangulatedTake& out) {
  std::vector<double> all;
  for (std::size_t c = 0; c < rig.size(); ++c) {
    out.cameras[c].median_reprojection_px = median_of(residuals[c]);
    all.insert(all.end(), residuals[c].begin(), residuals[c].end());
  }
  if (out.unlabelled) return;
  const double bound = std::isfinite(out.threshold_px)
                           ? out.threshold_px
                           : robust_threshold_px(all, options.automatic);
  for (std::size_t c = 0; c < rig.size(); ++c) {
    const CameraUse& use = out.cameras[c];
    if (residuals[c].empty() || !(use.median_reprojection_px > bound)) continue;
    out.warnings.push_back(fmt::format(
        "camera {}: median {:.0f} px, {:.0f} % of its observations dropped: check its calibration",
        rig[c].name, use.median_reprojection_px, 100.0 * use.dropped_fraction()));
  }
}

}  // namespace

core::Result<void> TakeTriangulationOptions::validate() const {
  if (!(frame_rate >= 0.0) || !std::isfinite(frame_rate))
    return core::invalid_argument("frame_rate must be a positive number of frames per second");
  KINEMA_TRY(automatic.validate());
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
  TriangulationOptions t = options.triangulation;
  TriangulatedTake out;
  out.unlabelled = !obs->labelled();
  out.cameras.resize(rig.size());
  out.threshold_px = t.max_reprojection_px;
  std::vector<std::vector<double>> residuals(rig.size());
  std::vector<std::string> names = obs->markers;
  if (out.unlabelled) {
    std::vector<ObservationFrame> blobs;
    const auto matched = match_frames(rig, *obs, t, out, blobs);
    std::size_t most = 0;
    for (const auto& points : matched) most = std::max(most, points.size());
    for (std::size_t i = 0; i < most; ++i) names.push_back(fmt::format("U{}", i + 1));
    out.points_per_marker.assign(names.size(), 0);
    out.markers = make_trajectories(std::move(names), obs->frame_count(), fps);
    for (std::size_t f = 0; f < matched.size(); ++f) {
      for (std::size_t m = 0; m < matched[f].size(); ++m) {
        const MatchedPoint& p = matched[f][m];
        const auto camera_of = [&](std::size_t k) {
          return blobs[f][static_cast<std::size_t>(p.blobs[k])].camera;
        };
        record(out, f, m, p.point, camera_of);
        for (std::size_t k = 0; k < p.point.used.size(); ++k) {
          ++out.cameras[static_cast<std::size_t>(camera_of(k))].observations;
          residuals[static_cast<std::size_t>(camera_of(k))].push_back(p.point.reprojection_px[k]);
        }
      }
    }
  } else {
    out.points_per_marker.assign(names.size(), 0);
    out.markers = make_trajectories(std::move(names), obs->frame_count(), fps);
    const std::vector<PointViews> points = labelled_points(*obs, t, out);
    if (options.automatic_threshold && !std::isfinite(t.max_reprojection_px)) {
      out.threshold_automatic = true;
      out.threshold_px =
          estimate_threshold(rig, points, t, options.automatic, out.threshold_passes);
      if (std::isfinite(out.threshold_px)) {
        t.max_reprojection_px = out.threshold_px;
        t.ransac.threshold_px = out.threshold_px;
      }
    }
    triangulate_points(rig, points, t, out, residuals);
  }
  camera_statistics(rig, options, residuals, out);
  return out;
}

}  // namespace kinema::mocap
