#include "kinema/mocap/pipeline/evaluate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace kinema::mocap {
namespace {

using math::Vec2;
using math::Vec3;

// A point within this distance of a true marker reconstructs it (metres).
constexpr double kMatchDistance_m = 0.01;

double ratio(std::size_t a, std::size_t b) {
  return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b);
}

// The true projections of frame f in camera c, one per marker (NaN: not visible).
std::vector<Vec2> marker_pixels(const ObservationFrame& frame, int camera, std::size_t markers) {
  std::vector<Vec2> out(markers, Vec2::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (const Observation& o : frame)
    if (o.camera == camera && o.marker >= 0 && static_cast<std::size_t>(o.marker) < markers)
      out[static_cast<std::size_t>(o.marker)] = o.pixel;
  return out;
}

CameraEvaluation evaluate_camera(const Camera& camera, double rms_px,
                                 std::span<const Camera> truth) {
  CameraEvaluation e{.name = camera.name, .rms_px = rms_px};
  const auto t = find_camera(truth, camera.name);
  if (!t) return e;
  const Camera& real = truth[static_cast<std::size_t>(*t)];
  e.compared = true;
  e.position_error_m = (center_in_world(real) - center_in_world(camera)).norm();
  e.rotation_error_rad =
      real.cam_from_world.rotation.angularDistance(camera.cam_from_world.rotation);
  e.focal_error_px = camera.intrinsics.fx - real.intrinsics.fx;
  return e;
}

// Detections against the projections of the visible markers: recall and centroid error on the
// isolated ones (no other marker within both radii + 2 px), precision over all detections.
void evaluate_detection(const TakeObservations& detected, const GroundTruth& truth,
                        DetectionEvaluation& out) {
  auto found = to_rig_order(detected, truth.rig);
  auto projections = to_rig_order(truth.projections, truth.rig);
  if (!found || !projections) return;
  const std::size_t n_markers = truth.markers.markers.size();
  const std::size_t n_frames = std::min(found->frame_count(), projections->frame_count());
  std::size_t isolated = 0, hit = 0, matched = 0, total = 0;
  std::vector<double> centroid_errors;
  for (std::size_t f = 0; f < n_frames; ++f)
    for (std::size_t c = 0; c < truth.rig.size(); ++c) {
      const Camera& cam = truth.rig[c];
      const std::vector<Vec2> exact =
          marker_pixels(projections->frames[f], static_cast<int>(c), n_markers);
      const std::vector<Vec2> blobs = camera_pixels(found->frames[f], static_cast<int>(c));
      std::vector<double> radius(n_markers, 0.0);
      for (std::size_t m = 0; m < n_markers; ++m) {
        if (!exact[m].allFinite()) continue;
        const Vec3 in_cam = cam.cam_from_world.apply(truth.markers.at(f, m));
        radius[m] = cam.intrinsics.fx * 0.5 * truth.marker_diameter_m / std::max(in_cam.z(), 1e-3);
      }
      std::vector<char> used(blobs.size(), 0);
      for (std::size_t m = 0; m < n_markers; ++m) {
        if (!exact[m].allFinite()) continue;
        bool alone = true;
        for (std::size_t k = 0; k < n_markers; ++k)
          if (k != m && exact[k].allFinite() &&
              (exact[k] - exact[m]).norm() < radius[m] + radius[k] + 2.0)
            alone = false;
        int best = -1;
        double best_d = radius[m] + 1.0;
        for (std::size_t d = 0; d < blobs.size(); ++d) {
          const double e = (blobs[d] - exact[m]).norm();
          if (e < best_d) {
            best_d = e;
            best = static_cast<int>(d);
          }
        }
        if (best >= 0) used[static_cast<std::size_t>(best)] = 1;
        if (!alone) continue;
        ++isolated;
        if (best >= 0) {
          ++hit;
          centroid_errors.push_back(best_d);
        }
      }
      total += blobs.size();
      matched += static_cast<std::size_t>(std::count(used.begin(), used.end(), 1));
    }
  out.compared = true;
  out.recall = ratio(hit, isolated);
  out.precision = ratio(matched, total);
  out.centroid_error_px = summarise_errors(centroid_errors);
}

// Every marker seen by ≥ 2 cameras should be reconstructed; any other point is a ghost.
MarkerEvaluation evaluate_markers(const Reconstruction& r, const GroundTruth& truth) {
  MarkerEvaluation out;
  const std::size_t n_markers = truth.markers.markers.size();
  std::vector<double> errors;
  std::vector<int> seen(n_markers, 0);
  for (std::size_t f = 0; f < r.frame_count(); ++f) {
    const std::vector<Vec3>& points = r.points[f];
    std::vector<char> claimed(points.size(), 0);
    std::fill(seen.begin(), seen.end(), 0);
    for (const Observation& o : truth.projections.frames[f])
      if (o.marker >= 0 && static_cast<std::size_t>(o.marker) < n_markers)
        ++seen[static_cast<std::size_t>(o.marker)];
    for (std::size_t m = 0; m < n_markers; ++m) {
      const Vec3& x = truth.markers.at(f, m);
      int best = -1;
      double best_d = kMatchDistance_m;
      for (std::size_t p = 0; p < points.size(); ++p) {
        const double d = (points[p] - x).norm();
        if (d < best_d) {
          best_d = d;
          best = static_cast<int>(p);
        }
      }
      if (best >= 0) claimed[static_cast<std::size_t>(best)] = 1;
      if (seen[m] < 2) continue;
      ++out.expected;
      if (best >= 0) {
        ++out.reconstructed;
        errors.push_back(best_d);
      } else if (out.gap_examples.size() < 10) {
        out.gap_examples.push_back(
            {.frame = f, .marker = truth.markers.markers[m], .cameras = seen[m]});
      }
    }
    out.ghosts += static_cast<std::size_t>(std::count(claimed.begin(), claimed.end(), 0));
  }
  out.completeness = ratio(out.reconstructed, out.expected);
  out.gaps = out.expected - out.reconstructed;
  out.ghost_rate = ratio(out.ghosts, r.point_count());
  out.error_m = summarise_errors(errors);
  return out;
}

// Why the 3-D comparison cannot be made, or empty.
std::string missing_truth(const Reconstruction& r, const GroundTruth& truth) {
  if (truth.rig.empty() || truth.markers.markers.empty() || !truth.projections.labelled())
    return "not found (the true rig, markers and projections of a simulated take)";
  if (truth.markers.frame_count() != r.frame_count() ||
      truth.projections.frame_count() != r.frame_count())
    return fmt::format(
        "the truth has {} frames of markers and {} of projections, the "
        "reconstruction {}",
        truth.markers.frame_count(), truth.projections.frame_count(), r.frame_count());
  if (truth.markers.markers != truth.projections.markers)
    return "the true markers and the projections name different markers";
  if (truth.markers.positions.size() != truth.markers.frame_count() * truth.markers.markers.size())
    return "the true markers' positions do not cover their frames";
  return {};
}

}  // namespace

ErrorSummary summarise_errors(std::span<const double> errors) {
  ErrorSummary s;
  s.count = errors.size();
  if (errors.empty()) return s;
  std::vector<double> v(errors.begin(), errors.end());
  std::sort(v.begin(), v.end());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  s.p95 = v[std::min(
      v.size() - 1, static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1)];
  s.max = v.back();
  return s;
}

namespace {

TrackingEvaluation evaluate_tracking(const Reconstruction& r, const GroundTruth& truth) {
  const TrackedTake& t = *r.tracked;
  TrackingEvaluation out;
  out.trajectories = t.trajectories;
  out.named = t.named;
  out.seed_frame = t.seed_frame;
  out.swaps_repaired = t.swaps_repaired;
  out.unlabelled_points = t.unlabelled_points;
  out.gaps = t.fill.gaps.size();
  out.gaps_filled = t.fill.filled_count();
  out.seconds = t.seconds;
  const MarkerTrajectories& truth_markers = truth.markers;
  const MarkerTrajectories& labelled = t.labelled;
  if (truth_markers.frame_count() != labelled.frame_count() ||
      r.points.size() != labelled.frame_count())
    return out;
  constexpr double kNear = 0.01;
  for (std::size_t tm = 0; tm < truth_markers.markers.size(); ++tm) {
    const auto it =
        std::find(labelled.markers.begin(), labelled.markers.end(), truth_markers.markers[tm]);
    if (it == labelled.markers.end()) continue;
    out.compared = true;
    const auto column = static_cast<std::size_t>(it - labelled.markers.begin());
    for (std::size_t f = 0; f < labelled.frame_count(); ++f) {
      const Vec3& truth_p = truth_markers.at(f, tm);
      if (!truth_p.allFinite()) continue;
      const Vec3& named_p = labelled.at(f, column);
      const bool named_valid = named_p.allFinite();
      if (named_valid && (named_p - truth_p).norm() > kNear) ++out.wrong;
      bool reconstructed = false;
      for (const Vec3& p : r.points[f])
        reconstructed = reconstructed || (p - truth_p).norm() <= kNear;
      if (!reconstructed) continue;
      ++out.samples;
      if (named_valid && (named_p - truth_p).norm() <= kNear) ++out.correct;
    }
  }
  out.label_accuracy =
      out.samples == 0 ? 0.0 : static_cast<double>(out.correct) / static_cast<double>(out.samples);
  return out;
}

}  // namespace

Report evaluate(const Reconstruction& r, const GroundTruth& truth) {
  Report out;
  const WandCalibration& cal = r.calibration;
  out.frames = r.frame_count();
  out.from_images = r.detections.has_value();
  out.calibration_rms_px = cal.rms_px;
  out.calibration_frames_used = cal.frames_used;
  out.wand_length_mean_error_m = cal.wand_length_mean_error_m;
  out.wand_length_rms_error_m = cal.wand_length_rms_error_m;
  out.lframe_rms_m = cal.lframe_rms_m;
  out.calibration_seconds = r.calibration_seconds;
  out.points = r.point_count();
  for (int g : r.ghosts_rejected) out.ghosts_rejected += static_cast<std::size_t>(g);
  out.match_ms_per_frame =
      out.frames == 0 ? 0.0 : r.match_seconds * 1e3 / static_cast<double>(out.frames);
  for (std::size_t c = 0; c < r.rig().size(); ++c)
    out.cameras.push_back(evaluate_camera(
        r.rig()[c], c < cal.per_camera.size() ? cal.per_camera[c].rms_px : 0.0, truth.rig));
  out.ground_truth = missing_truth(r, truth);
  if (r.detections) {
    DetectionEvaluation d;
    d.merged = r.detections->merged;
    d.detect_us_per_image = r.detections->detect_seconds * 1e6 /
                            static_cast<double>(std::max<std::size_t>(1, r.detections->images));
    if (out.ground_truth.empty()) evaluate_detection(r.detections->observations, truth, d);
    out.detection = d;
  }
  if (out.ground_truth.empty()) out.markers_3d = evaluate_markers(r, truth);
  if (r.tracked) out.tracking = evaluate_tracking(r, truth);
  out.tracking_error = r.tracking_error;
  return out;
}

}  // namespace kinema::mocap
