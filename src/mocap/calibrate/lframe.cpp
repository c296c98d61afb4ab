// Step 5 of the wand calibration, and a tool of its own: the world frame from an L-frame.
#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <vector>

#include "kinema/math/rigid_transform.hpp"
#include "kinema/mocap/calibrate/wand.hpp"
#include "kinema/mocap/triangulate/correspondence.hpp"

namespace kinema::mocap {
namespace {

using math::Vec3;

// Branch-and-bound over the assignments of `points` to the layout's markers (at most 14 points
// are tried): the one whose pairwise distances best match the layout's, by the sum of squared
// differences. Returns the point index of each marker and the sum, or an empty assignment.
struct Identification {
  std::vector<int> point_of_marker;
  double cost = std::numeric_limits<double>::infinity();
};
Identification identify_markers(std::span<const Vec3> points, std::span<const Vec3> layout) {
  const std::size_t n = layout.size();
  Identification best;
  std::vector<int> assign(n, -1);
  std::vector<char> taken(points.size(), 0);
  const auto search = [&](auto&& self, std::size_t depth, double cost) -> void {
    if (cost >= best.cost) return;
    if (depth == n) {
      best.cost = cost;
      best.point_of_marker = assign;
      return;
    }
    for (std::size_t p = 0; p < points.size(); ++p) {
      if (taken[p]) continue;
      double add = 0.0;
      for (std::size_t q = 0; q < depth; ++q) {
        const double dm = (points[p] - points[static_cast<std::size_t>(assign[q])]).norm();
        const double dl = (layout[depth] - layout[q]).norm();
        add += (dm - dl) * (dm - dl);
      }
      taken[p] = 1;
      assign[depth] = static_cast<int>(p);
      self(self, depth + 1, cost + add);
      taken[p] = 0;
    }
  };
  search(search, 0, 0.0);
  return best;
}

// One frame's unlabelled points (match_unlabelled on its blobs); kInvalidArgument for a blob of
// a camera outside the rig.
core::Result<std::vector<Vec3>> reconstruct_frame(std::span<const Camera> rig,
                                                  const ObservationFrame& frame,
                                                  const CorrespondenceOptions& matching,
                                                  std::vector<Observation>& blobs) {
  blobs.clear();
  for (const Observation& o : frame) {
    if (o.camera < 0 || static_cast<std::size_t>(o.camera) >= rig.size())
      return core::invalid_argument(fmt::format(
          "an L-frame blob's camera {} is not one of the rig's {}", o.camera, rig.size()));
    blobs.push_back({.camera = o.camera, .pixel = o.pixel});  // weights and labels ignored
  }
  const CorrespondenceResult matched = match_unlabelled(rig, blobs, matching);
  std::vector<Vec3> points;
  for (const auto& m : matched.points) points.push_back(m.point.point_in_world);
  return points;
}

}  // namespace

core::Result<RigAlignment> align_to_lframe(std::span<Camera> rig, const LFrame& lframe,
                                           std::span<const ObservationFrame> frames,
                                           const CorrespondenceOptions& matching) {
  const auto& layout = lframe.markers_in_world;
  if (layout.size() < 3 || layout.size() > 8)
    return core::invalid_argument("an L-frame has 3 to 8 markers");
  if (frames.empty())
    return core::invalid_argument("the L-frame needs at least one frame of blobs");
  KINEMA_TRY(matching.validate());
  const std::size_t n = layout.size();
  const double pairs = static_cast<double>(n * (n - 1) / 2);
  std::vector<Vec3> sum(n, Vec3::Zero());
  std::vector<int> count(n, 0);
  std::vector<Vec3> identified;  // the markers as first identified
  double best_found = std::numeric_limits<double>::infinity();
  std::vector<Observation> blobs;
  for (const ObservationFrame& frame : frames) {
    auto reconstructed = reconstruct_frame(rig, frame, matching, blobs);
    if (!reconstructed) return reconstructed.error();
    std::vector<Vec3>& points = *reconstructed;
    if (identified.empty()) {
      if (points.size() < n) continue;
      if (points.size() > 14) points.resize(14);
      const Identification best = identify_markers(points, layout);
      best_found = std::min(best_found, std::sqrt(best.cost / pairs));
      if (best.point_of_marker.empty() || !(std::sqrt(best.cost / pairs) < 0.01)) continue;
      for (int a : best.point_of_marker) identified.push_back(points[static_cast<std::size_t>(a)]);
    }
    // Each marker: the nearest point within 2 cm of where it was identified.
    for (std::size_t i = 0; i < n; ++i) {
      double nearest = 0.02;
      int pick = -1;
      for (std::size_t p = 0; p < points.size(); ++p) {
        const double d = (points[p] - identified[i]).norm();
        if (d < nearest) {
          nearest = d;
          pick = static_cast<int>(p);
        }
      }
      if (pick >= 0) {
        sum[i] += points[static_cast<std::size_t>(pick)];
        ++count[i];
      }
    }
  }
  if (identified.empty())
    return core::numerical_error(
        std::isfinite(best_found)
            ? fmt::format(
                  "no reconstructed points match the L-frame's distances (best RMS {:.1f} mm)",
                  best_found * 1000.0)
            : fmt::format("the L-frame's {} markers were not all reconstructed in any frame", n));
  std::vector<Vec3> measured;
  for (std::size_t i = 0; i < n; ++i) measured.push_back(sum[i] / count[i]);
  const math::RigidFit fit = math::fit_rigid_transform(measured, layout);
  RigAlignment out;
  out.new_from_old = fit.b_from_a;
  out.rms_m = fit.rms_m;
  const math::RigidTransform old_from_new = out.new_from_old.inverse();
  for (Camera& c : rig) c.cam_from_world = c.cam_from_world * old_from_new;
  return out;
}

}  // namespace kinema::mocap
